// The C++17 wrapper (antik.hpp): the bundled PUMA 560 poses solved, each converged
// solution checked by the robot's FK against the target, exceptions for bad input,
// move-only handles, getPositionIK's determinism.
// Usage: solve_cpp POSES.csv [N]. Exits 0 when every check holds.
#include "antik.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

static int failures = 0;
#define CHECK(cond, msg)                                                      \
    do {                                                                      \
        if (!(cond)) {                                                        \
            std::cerr << "FAIL " << __FILE__ << ":" << __LINE__ << ": " << msg \
                      << "\n";                                                \
            failures++;                                                       \
        }                                                                     \
    } while (0)

static std::vector<double> read_poses(const std::string& path, std::size_t max) {
    std::ifstream f(path);
    std::string line;
    std::vector<double> out;
    std::getline(f, line);  // the header
    while (out.size() / 7 < max && std::getline(f, line)) {
        std::stringstream s(line.substr(line.find(',') + 1));
        std::string v;
        while (std::getline(s, v, ',')) out.push_back(std::stod(v));
    }
    return out;
}

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: " << argv[0] << " POSES.csv [N]\n";
        return 2;
    }
    std::size_t max = argc > 2 ? std::stoul(argv[2]) : static_cast<std::size_t>(-1);
    std::vector<double> poses = read_poses(argv[1], max);
    std::cout << "antik " << antik::version() << ", " << poses.size() / 7 << " poses\n";
    antik::Robot robot = antik::Robot::builtin("puma560");
    antik::Solver solver(robot);
    antik::Batch b = solver.solve(poses, 7);
    {
        // Sampled poses: the FK of their joints, all solved.
        std::vector<double> q;
        std::vector<double> s = robot.sample(8, 3, &q);
        std::vector<double> t = robot.fk(q);
        for (std::size_t k = 0; k < 8; k++)
            for (int i = 0; i < 3; i++)
                if (std::abs(t[k * 16 + 4 * i + 3] - s[k * 7 + i]) > 1e-9) {
                    std::cerr << "sample " << k << " is not the FK of its joints\n";
                    return 1;
                }
        antik::Batch sb = solver.solve(s, 7);
        for (std::size_t k = 0; k < sb.n; k++)
            if (!sb.converged(k)) {
                std::cerr << "sample " << k << " not solved\n";
                return 1;
            }
    }
    {
        // A sphere model made here, read back, and clearances with their flags
        // (spheres along the links carry no buffers: free is a clearance ≥ 0).
        std::string yaml = robot.spheres("links", 0.05, 0.0, 100);
        if (yaml.rfind("# antik spheres --robot puma560 --from links --radius 0.05 --samples 100", 0) != 0) {
            std::cerr << "spheres: " << yaml.substr(0, 100) << "\n";
            return 1;
        }
        std::string path = "/tmp/antik-cpp-spheres-" + std::to_string(::getpid()) + ".yml";
        std::ofstream(path) << yaml;
        antik::Collision c(robot, path, "data/worlds/ten_boxes.yml");
        std::remove(path.c_str());
        std::vector<double> q = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        std::vector<uint8_t> free;
        std::vector<double> d = c.clearance(robot, q, &free);
        for (std::size_t k = 0; k < d.size(); k++)
            CHECK(std::isfinite(d[k]) && free[k] == (d[k] >= 0), "clearance " << k << ": " << d[k]);
        bool threw = false;
        try {
            robot.spheres("links", -1.0);
        } catch (const antik::Error& e) {
            threw = std::string(e.what()).find("radius") != std::string::npos;
        }
        CHECK(threw, "a negative radius is refused by name");
    }
    std::size_t ok = 0;
    for (std::size_t p = 0; p < b.n; p++) {
        if (!b.converged(p)) continue;
        std::vector<double> q(b.q.begin() + p * b.dof, b.q.begin() + (p + 1) * b.dof);
        std::vector<double> t = robot.fk(q);
        const double* x = &poses[7 * p];
        double dx = t[3] - x[0], dy = t[7] - x[1], dz = t[11] - x[2];
        CHECK(std::sqrt(dx * dx + dy * dy + dz * dz) <= 1e-5 * (1 + 1e-6), "pose " << p << " is off");
        ok++;
    }
    std::cout << "batch: " << ok << " of " << b.n << " converged\n";
    CHECK(ok * 100 >= b.n * 99, "only " << ok << " converged");
    // Handles move; the moved-from one is empty and frees nothing.
    antik::Solver moved = std::move(solver);
    std::vector<double> q0 = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1};
    std::vector<double> pose = robot.fk(q0);
    std::vector<double> seed = {0.15, -0.35, 0.25, 0.25, 0.45, -0.05};
    std::vector<double> a = moved.position_ik(pose, seed), c = moved.position_ik(pose, seed);
    CHECK(a == c, "position_ik is not deterministic");
    // Bad input throws antik::Error with the library's message.
    try {
        antik::Robot::from_urdf_string("<robot name='x'>");
        CHECK(false, "a broken URDF gave a robot");
    } catch (const antik::Error& e) {
        CHECK(e.code() == ANTIK_CODE_BAD_INPUT, "code " << e.code() << ": " << e.what());
    }
    try {
        moved.search_ik(pose, seed, 0.0);
        CHECK(false, "a zero timeout was taken");
    } catch (const antik::Error& e) {
        CHECK(e.code() == ANTIK_CODE_INVALID_ARGUMENT && std::string(e.what()).find("timeout") != std::string::npos,
              e.what());
    }
    try {
        antik::Robot::builtin("no-such-arm");
        CHECK(false, "an unknown robot");
    } catch (const antik::Error& e) {
        CHECK(std::string(e.what()).find("no-such-arm") != std::string::npos, e.what());
    }
    // An SRDF alone (self-collision) with a package folder; a package named twice
    // throws.
    {
        antik::Robot urdf = antik::Robot::from_urdf("data/robots/puma560.urdf", "link0", "tool");
        const char* srdf = "/tmp/antik-cpp-test.srdf";
        std::FILE* f = std::fopen(srdf, "w");
        std::fputs("<robot name='puma560'><disable_collisions link1='link1' link2='link3' reason='Never'/></robot>\n", f);
        std::fclose(f);
        antik::Collision self(urdf, "", "", srdf, {"puma=data/robots/puma"});
        antik::SolverOptions so;
        antik::Solver checked(urdf, so, self);
        try {
            antik::Collision twice(urdf, "", "", srdf, {"puma=data/robots/puma", "puma=data/robots/puma"});
            CHECK(false, "a package named twice");
        } catch (const antik::Error& e) {
            CHECK(std::string(e.what()).find("given twice") != std::string::npos, e.what());
        }
        std::remove(srdf);
    }
    {
        // Several targets: a torso turning two one-joint arms; both hands' positions,
        // checked by this file's own FK.
        auto joint = [](const char* n, const char* p, const char* c, const char* xyz) {
            return std::string("<joint name='") + n + "' type='revolute'><parent link='" + p +
                   "'/><child link='" + c + "'/><origin xyz='" + xyz +
                   "'/><axis xyz='0 0 1'/><limit lower='-2' upper='2' effort='1' velocity='1'/></joint>";
        };
        std::string urdf = "<robot name='t'><link name='b'/><link name='t'/><link name='l'/><link name='r'/>" +
                           joint("yaw", "b", "t", "0 0 0") + joint("left", "t", "l", "0 0.2 0") +
                           joint("right", "t", "r", "0 -0.2 0") +
                           "<link name='lh'/><link name='rh'/>"
                           "<joint name='lf' type='fixed'><parent link='l'/><child link='lh'/><origin xyz='0.3 0 0'/></joint>"
                           "<joint name='rf' type='fixed'><parent link='r'/><child link='rh'/><origin xyz='0.3 0 0'/></joint>"
                           "</robot>";
        antik::Tree tree = antik::Tree::from_urdf_string(urdf);
        CHECK(tree.dof() == 3 && tree.joint_names()[1] == "left", "tree joints");
        antik::TargetSolver ts(tree, {"lh", "rh"}, {false, false});
        auto hand = [](double yaw, double a, double side, double* p) {
            double x = 0.3 * std::cos(a), y = side + 0.3 * std::sin(a);
            p[0] = std::cos(yaw) * x - std::sin(yaw) * y;
            p[1] = std::sin(yaw) * x + std::cos(yaw) * y;
            p[2] = 0.0;
        };
        std::vector<double> poses;
        const double q[3][3] = {{0.3, 0.5, -0.4}, {-1.0, 1.2, 0.1}, {1.5, -0.7, 0.9}};
        for (auto& j : q) {
            double l[3], r[3];
            hand(j[0], j[1], 0.2, l);
            hand(j[0], j[2], -0.2, r);
            poses.insert(poses.end(), {l[0], l[1], l[2], 1, 0, 0, 0, r[0], r[1], r[2], 1, 0, 0, 0});
        }
        antik::TargetBatch tb = ts.solve(poses);
        for (std::size_t k = 0; k < tb.rows; k++) {
            CHECK(tb.status[k] == ANTIK_STATUS_CONVERGED, "several targets: row " << k);
            double l[3], r[3];
            const double* j = &tb.q[k * 3];
            hand(j[0], j[1], 0.2, l);
            hand(j[0], j[2], -0.2, r);
            for (int a = 0; a < 3; a++) {
                CHECK(std::fabs(l[a] - poses[k * 14 + a]) < 1e-5, "left hand, row " << k);
                CHECK(std::fabs(r[a] - poses[k * 14 + 7 + a]) < 1e-5, "right hand, row " << k);
            }
        }
        try {
            antik::TargetSolver bad(tree, {"nope"}, {true});
            CHECK(false, "an unknown link accepted");
        } catch (const antik::Error& e) {
            CHECK(std::string(e.what()).find("nope") != std::string::npos, e.what());
        }
    }
    if (failures) std::cerr << failures << " checks failed\n";
    else std::cout << "every check holds\n";
    return failures ? 1 : 0;
}
