// A complete C++17 program: solve two UR5 poses made by FK, then MoveIt's
// searchPositionIK from a seed. Built and run by crates/antik-ffi/tests/run.sh.
//   cargo build --release -p antik-ffi
//   c++ -std=c++17 solve.cpp -Icrates/antik-ffi/include -Ltarget/release -lantik_ffi
//       -Wl,-rpath,"$PWD/target/release" -o solve     (one line)
#include <cstdio>
#include <vector>

#include "antik.hpp"

int main() {
    try {
        antik::Robot robot = antik::Robot::builtin("ur5");
        std::vector<double> joints = {0.1, -1.0, 1.2, -0.5, 1.4, 0.3, 0.6, -1.3, 1.0, -0.2, 1.1, -0.4};
        std::vector<double> poses = robot.fk(joints);   // row-major 4×4 matrices
        antik::Solver solver(robot);                    // antik::SolverOptions, antik::Collision
        antik::Batch b = solver.solve(poses, 16);       // b.q (n·k·dof), b.status, b.pos_err
        for (std::size_t p = 0; p < b.n; p++)
            std::printf("pose %zu: status %d, q1 %.4f\n", p, b.status[p], b.q[p * b.k * b.dof]);
        std::vector<double> pose(poses.begin(), poses.begin() + 16);
        std::vector<double> seed = {0.15, -0.95, 1.15, -0.45, 1.35, 0.25};
        std::vector<double> q = solver.search_ik(pose, seed, 0.005, {0.1, 0.1, 0.1, 0.1, 0.1, 0.1});
        std::printf("nearest the seed: q1 %.4f\n", q[0]);
        return 0;
    } catch (const antik::Error& e) {  // search_ik: code ANTIK_CODE_TIMEOUT when nothing is found in time
        std::fprintf(stderr, "antik error %d: %s\n", e.code(), e.what());
        return 1;
    }
}
