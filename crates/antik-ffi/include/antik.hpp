// antik's C++17 wrapper over the C ABI (antik.h): RAII handles, exceptions,
// std::vector in and out. Header-only; link with -lantik_ffi.
//
//   antik::Robot robot = antik::Robot::builtin("puma560");
//   antik::Solver solver(robot);                 // antik::SolverOptions{} for the defaults
//   antik::Batch out = solver.solve(poses7, 7);  // poses: N×7 (x y z qw qx qy qz) or N×16
//   std::vector<double> q = solver.position_ik(pose7, seed);   // throws antik::Error
//
// A Solver may be used from several threads at once; handles are move-only.
#ifndef ANTIK_HPP
#define ANTIK_HPP

#include "antik.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace antik {

/// A failed call: its code (AntikCode) and antik's message.
class Error : public std::runtime_error {
public:
    Error(int32_t code, const std::string& what) : std::runtime_error(what), code_(code) {}
    /// The AntikCode (negative).
    int32_t code() const noexcept { return code_; }

private:
    int32_t code_;
};

namespace detail {
inline std::string last_error(const char* fallback) {
    const char* e = antik_last_error();
    return e ? std::string(e) : std::string(fallback);
}
inline void check(int32_t code) {
    if (code < 0) throw Error(code, last_error("antik call failed"));
}
template <class T>
T* must(T* p) {
    if (!p) throw Error(antik_last_error_code(), last_error("antik returned no handle"));
    return p;
}
}  // namespace detail

/// antik's version.
inline std::string version() { return antik_version(); }

/// A robot: a built-in, a TOML DH file or a URDF chain.
class Robot {
public:
    static Robot builtin(const std::string& name) {
        return Robot(detail::must(antik_robot_builtin(name.c_str())));
    }
    static Robot from_toml(const std::string& path) {
        return Robot(detail::must(antik_robot_from_toml(path.c_str())));
    }
    /// The chain from `base` to `tip` (empty: the root link, the single leaf).
    static Robot from_urdf(const std::string& path, const std::string& base = "",
                           const std::string& tip = "") {
        return Robot(detail::must(antik_robot_from_urdf(
            path.c_str(), base.empty() ? nullptr : base.c_str(), tip.empty() ? nullptr : tip.c_str())));
    }
    static Robot from_urdf_string(const std::string& urdf, const std::string& base = "",
                                  const std::string& tip = "") {
        return Robot(detail::must(antik_robot_from_urdf_string(
            urdf.c_str(), base.empty() ? nullptr : base.c_str(), tip.empty() ? nullptr : tip.c_str())));
    }
    /// This robot with a joint beside its chain (a finger) held at `value`.
    /// The robot with its tool frame at `pose` (x y z qw qx qy qz) in the frame of
    /// `link` (antik_robot_with_tool).
    Robot with_tool(const std::string& link, const std::array<double, 7>& pose) const {
        return Robot(detail::must(antik_robot_with_tool(p_, link.c_str(), pose.data())));
    }
    Robot with_hold(const std::string& joint, double value) const {
        return Robot(detail::must(antik_robot_with_hold(p_, joint.c_str(), value)));
    }
    Robot(Robot&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Robot& operator=(Robot&& o) noexcept {
        if (this != &o) {
            antik_robot_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    Robot(const Robot&) = delete;
    Robot& operator=(const Robot&) = delete;
    ~Robot() { antik_robot_free(p_); }

    /// Number of joints.
    std::size_t dof() const { return antik_robot_dof(p_); }
    /// `lower, upper` a joint (2·dof values).
    std::vector<double> limits() const {
        std::vector<double> out(2 * dof());
        detail::check(antik_robot_limits(p_, out.data()));
        return out;
    }
    /// The tool poses (row-major 4×4, 16 values each) of joint vectors (dof each).
    std::vector<double> fk(const std::vector<double>& q) const {
        std::size_t n = dof() ? q.size() / dof() : 0;
        if (n * dof() != q.size()) throw Error(ANTIK_CODE_INVALID_ARGUMENT, "fk: q is not whole joint vectors");
        std::vector<double> out(16 * n);
        detail::check(antik_fk(p_, q.data(), n, out.data()));
        return out;
    }
    /// `n` random poses (n·7: x y z qw qx qy qz) as `antik sample --seed` makes
    /// them; the joints each came from (n·dof) into `q` when given.
    std::vector<double> sample(std::size_t n, uint64_t seed, std::vector<double>* q = nullptr) const {
        std::vector<double> poses(n * 7);
        if (q) q->assign(n * dof(), 0.0);
        detail::check(antik_sample(p_, n, seed, poses.data(), q ? q->data() : nullptr));
        return poses;
    }
    /// A sphere model (cuRobo's YAML) as `antik spheres` writes it: `source`
    /// "auto", "collision" or "links"; 0 for `radius`, `max_error` or `samples`
    /// takes the default; `srdf` empty: none (antik_spheres).
    std::string spheres(const std::string& source = "auto", double radius = 0.0, double max_error = 0.0,
                        std::size_t samples = 0, const std::string& srdf = "",
                        const std::vector<std::string>& package_paths = {}) const {
        std::vector<const char*> pk;
        for (const auto& p : package_paths) pk.push_back(p.c_str());
        char* text = detail::must(antik_spheres(p_, source.c_str(), radius, max_error,
                                                srdf.empty() ? nullptr : srdf.c_str(),
                                                pk.empty() ? nullptr : pk.data(), pk.size(), samples));
        std::string out(text);
        antik_string_free(text);
        return out;
    }
    const AntikRobot* get() const noexcept { return p_; }

private:
    explicit Robot(AntikRobot* p) : p_(p) {}
    AntikRobot* p_;
};

/// A collision model: a sphere file and a world file (either may be empty; no
/// sphere file: spheres made from the URDF's geometry), and optionally an SRDF
/// (empty: none; alone: self-collision only), `NAME=DIR` package folders and the
/// fit's error (metres; 0: the defaults), as antik_collision_from_files_ex.
class Collision {
public:
    Collision(const Robot& robot, const std::string& spheres, const std::string& world,
              const std::string& srdf = "", const std::vector<std::string>& package_paths = {},
              double max_error = 0.0)
        : p_(nullptr) {
        std::vector<const char*> pk;
        for (const auto& p : package_paths) pk.push_back(p.c_str());
        p_ = detail::must(antik_collision_from_files_ex(
            robot.get(), spheres.empty() ? nullptr : spheres.c_str(),
            world.empty() ? nullptr : world.c_str(), srdf.empty() ? nullptr : srdf.c_str(),
            pk.empty() ? nullptr : pk.data(), pk.size(), max_error));
    }
    Collision(Collision&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Collision& operator=(Collision&& o) noexcept {
        if (this != &o) {
            antik_collision_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    Collision(const Collision&) = delete;
    Collision& operator=(const Collision&) = delete;
    ~Collision() { antik_collision_free(p_); }
    /// The clearance of joint vectors (dof each) of `robot`, as `antik clearance`
    /// measures it (NaN with nothing to check); each vector's collision-free flag
    /// into `free` when given (antik_clearance).
    std::vector<double> clearance(const Robot& robot, const std::vector<double>& q,
                                  std::vector<uint8_t>* free = nullptr) const {
        std::size_t dof = robot.dof(), n = dof ? q.size() / dof : 0;
        if (n * dof != q.size()) throw Error(ANTIK_CODE_INVALID_ARGUMENT, "clearance: q is not whole joint vectors");
        std::vector<double> out(n);
        if (free) free->assign(n, 0);
        detail::check(antik_clearance(p_, robot.get(), q.data(), n, out.data(), free ? free->data() : nullptr));
        return out;
    }
    const AntikCollision* get() const noexcept { return p_; }

private:
    AntikCollision* p_;
};

/// A solver's options (antik_solver_options_default's values).
struct SolverOptions {
    AntikSolverOptions c = antik_solver_options_default();
};

/// A batch's outcome: n poses × k solutions × dof joints (NaN where fewer).
struct Batch {
    std::size_t n = 0, k = 0, dof = 0;
    std::vector<double> q;         // n·k·dof
    std::vector<int32_t> status;   // n, AntikStatus
    std::vector<double> pos_err;   // n·k
    std::vector<double> rot_err;   // n·k
    bool converged(std::size_t p) const { return status[p] == ANTIK_STATUS_CONVERGED; }
};

/// A solver over a robot (it keeps what it needs of the robot and the model).
class Solver {
public:
    explicit Solver(const Robot& robot, const SolverOptions& opts = SolverOptions{})
        : p_(detail::must(antik_solver_new(robot.get(), &opts.c))), dof_(robot.dof()) {}
    Solver(const Robot& robot, const SolverOptions& opts, const Collision& collision) : dof_(robot.dof()) {
        AntikSolverOptions o = opts.c;
        o.collision = collision.get();
        p_ = detail::must(antik_solver_new(robot.get(), &o));
    }
    Solver(Solver&& o) noexcept : p_(std::exchange(o.p_, nullptr)), dof_(o.dof_) {}
    Solver& operator=(Solver&& o) noexcept {
        if (this != &o) {
            antik_solver_free(p_);
            p_ = std::exchange(o.p_, nullptr);
            dof_ = o.dof_;
        }
        return *this;
    }
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;
    ~Solver() { antik_solver_free(p_); }

    /// Solves poses (`width` 7 or 16 values each), seeded by `seeds` (n·dof, or
    /// empty), up to `k` solutions a pose.
    Batch solve(const std::vector<double>& poses, std::size_t width,
                const std::vector<double>& seeds = {}, std::size_t k = 1) const {
        return run(antik_solve, poses, width, seeds, k);
    }
    /// As solve, the solutions nearest each seed first (`seeds` required).
    Batch solve_closest(const std::vector<double>& poses, std::size_t width,
                        const std::vector<double>& seeds, std::size_t k = 1) const {
        return run(antik_solve_closest, poses, width, seeds, k);
    }
    /// getPositionIK: the solution nearest `seed`, deterministic; throws antik::Error
    /// (code ANTIK_CODE_NO_SOLUTION) when there is none.
    std::vector<double> position_ik(const std::vector<double>& pose, const std::vector<double>& seed) const {
        std::vector<double> q(dof_);
        check_seed(seed);
        detail::check(antik_position_ik(p_, pose.data(), pose.size(), seed.data(), q.data()));
        return q;
    }
    /// searchPositionIK: a solution within `timeout_s`, each joint within
    /// `consistency[j]` of the seed's (empty: none); throws antik::Error (code
    /// ANTIK_CODE_TIMEOUT) when none was found in time.
    std::vector<double> search_ik(const std::vector<double>& pose, const std::vector<double>& seed,
                                  double timeout_s, const std::vector<double>& consistency = {}) const {
        std::vector<double> q(dof_);
        check_seed(seed);
        if (!consistency.empty() && consistency.size() != dof_)
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "search_ik: consistency limits need one value a joint");
        detail::check(antik_search_ik(p_, pose.data(), pose.size(), seed.data(), timeout_s,
                                      consistency.empty() ? nullptr : consistency.data(), q.data()));
        return q;
    }
    const AntikSolver* get() const noexcept { return p_; }

private:
    using Fn = int32_t (*)(const AntikSolver*, const double*, std::size_t, std::size_t, const double*,
                           std::size_t, double*, int32_t*, double*, double*);
    void check_seed(const std::vector<double>& seed) const {
        if (seed.size() != dof_) throw Error(ANTIK_CODE_INVALID_ARGUMENT, "seed: need one value a joint");
    }
    Batch run(Fn f, const std::vector<double>& poses, std::size_t width, const std::vector<double>& seeds,
              std::size_t k) const {
        if (width == 0 || poses.size() % width != 0)
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "solve: poses are not whole rows of width values");
        Batch b;
        b.n = poses.size() / width;
        b.k = k;
        b.dof = dof_;
        if (!seeds.empty() && seeds.size() != b.n * dof_)
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "solve: seeds need n·dof values");
        b.q.resize(b.n * k * dof_);
        b.status.resize(b.n);
        b.pos_err.resize(b.n * k);
        b.rot_err.resize(b.n * k);
        detail::check(f(p_, poses.data(), b.n, width, seeds.empty() ? nullptr : seeds.data(), k, b.q.data(),
                        b.status.data(), b.pos_err.data(), b.rot_err.data()));
        return b;
    }
    AntikSolver* p_ = nullptr;
    std::size_t dof_;
};

/// A URDF robot loaded whole, for several targets at once (antik_tree_from_urdf).
class Tree {
public:
    static Tree from_urdf(const std::string& path) { return Tree(detail::must(antik_tree_from_urdf(path.c_str()))); }
    static Tree from_urdf_string(const std::string& urdf) {
        return Tree(detail::must(antik_tree_from_urdf_string(urdf.c_str())));
    }
    Tree(Tree&& o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Tree& operator=(Tree&& o) noexcept {
        if (this != &o) {
            antik_tree_free(p_);
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    Tree(const Tree&) = delete;
    Tree& operator=(const Tree&) = delete;
    ~Tree() { antik_tree_free(p_); }

    /// Number of free joints.
    std::size_t dof() const { return antik_tree_dof(p_); }
    /// The free joints' names, in the URDF's order (the columns of `q`).
    std::vector<std::string> joint_names() const {
        std::vector<std::string> out;
        for (std::size_t i = 0; i < dof(); i++) out.emplace_back(antik_tree_joint_name(p_, i));
        return out;
    }
    const AntikTree* handle() const { return p_; }

private:
    explicit Tree(AntikTree* p) : p_(p) {}
    AntikTree* p_ = nullptr;
};

/// Rows of several targets solved: `q` rows·dof, `status` (ANTIK_STATUS_*), `errors`
/// rows·targets·2 (position, rotation), `base` rows·7.
struct TargetBatch {
    std::size_t rows = 0, targets = 0, dof = 0;
    std::vector<double> q, errors, base;
    std::vector<int32_t> status;
};

/// A several-target solver over a tree (antik_target_solver_new): `labels` are
/// links (`link@ref` relative), `whole_pose[k]` false for a position target.
class TargetSolver {
public:
    TargetSolver(const Tree& tree, const std::vector<std::string>& labels, const std::vector<bool>& whole_pose,
                 const AntikTargetOptions& options = antik_target_options_default())
        : targets_(labels.size()), dof_(tree.dof()) {
        if (whole_pose.size() != labels.size())
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "TargetSolver: one whole_pose flag a label");
        std::vector<const char*> c;
        std::vector<unsigned char> w;
        for (std::size_t k = 0; k < labels.size(); k++) {
            c.push_back(labels[k].c_str());
            w.push_back(whole_pose[k] ? 1 : 0);
        }
        p_ = detail::must(antik_target_solver_new(tree.handle(), c.data(), w.data(), c.size(), &options));
    }
    TargetSolver(TargetSolver&& o) noexcept
        : p_(std::exchange(o.p_, nullptr)), targets_(o.targets_), dof_(o.dof_) {}
    TargetSolver(const TargetSolver&) = delete;
    TargetSolver& operator=(const TargetSolver&) = delete;
    ~TargetSolver() { antik_target_solver_free(p_); }

    /// Solves rows of poses (rows·targets·7: x y z qw qx qy qz a target, in the
    /// labels' order), each from its seed (rows·dof) when `seeds` is not empty.
    TargetBatch solve(const std::vector<double>& poses, const std::vector<double>& seeds = {},
                      uint64_t first_row = 0) const {
        TargetBatch b;
        b.targets = targets_;
        b.dof = dof_;
        b.rows = targets_ ? poses.size() / (7 * targets_) : 0;
        if (b.rows * 7 * targets_ != poses.size())
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "solve: poses need rows·targets·7 values");
        if (!seeds.empty() && seeds.size() != b.rows * dof_)
            throw Error(ANTIK_CODE_INVALID_ARGUMENT, "solve: seeds need rows·dof values");
        b.q.resize(b.rows * dof_);
        b.status.resize(b.rows);
        b.errors.resize(b.rows * targets_ * 2);
        b.base.resize(b.rows * 7);
        detail::check(antik_solve_targets(p_, poses.data(), b.rows, seeds.empty() ? nullptr : seeds.data(),
                                          first_row, b.q.data(), b.status.data(), b.errors.data(), b.base.data()));
        return b;
    }

private:
    AntikTargetSolver* p_ = nullptr;
    std::size_t targets_;
    std::size_t dof_;
};

}  // namespace antik

#endif  // ANTIK_HPP
