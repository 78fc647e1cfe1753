/* A complete C program: solve three PUMA 560 poses made by FK, then MoveIt's
 * getPositionIK from a seed. Built and run by crates/antik-ffi/tests/run.sh.
 *   cargo build --release -p antik-ffi
 *   cc solve.c -Icrates/antik-ffi/include -Ltarget/release -lantik_ffi -lm \
 *      -Wl,-rpath,"$PWD/target/release" -o solve      # or LD_LIBRARY_PATH=target/release
 *   cc solve.c -Icrates/antik-ffi/include target/release/libantik_ffi.a -lm -lpthread -ldl -o solve
 */
#include <stdio.h>

#include "antik.h"

int main(void) {
    AntikRobot* robot = antik_robot_builtin("puma560"); /* or antik_robot_from_urdf(path, base, tip) */
    if (!robot) {
        fprintf(stderr, "%s\n", antik_last_error());
        return 1;
    }
    enum { N = 3, DOF = 6 };
    double joints[N][DOF] = {{0.1, -0.4, 0.3, 0.2, 0.5, -0.1}, {0.5, 0.2, -0.3, 0.0, 0.8, 1.0}, {-1.0, -0.6, 0.4, 0.3, -0.5, 0.2}};
    double poses[N * 16]; /* row-major 4×4 matrices (or N×7: x y z qw qx qy qz) */
    if (antik_fk(robot, &joints[0][0], N, poses) != ANTIK_CODE_OK) return 1;

    AntikSolverOptions o = antik_solver_options_default(); /* backend, tolerances, solutions, … */
    o.prefer = ANTIK_PREFER_FIRST;
    AntikSolver* solver = antik_solver_new(robot, &o);
    if (!solver) {
        fprintf(stderr, "%s\n", antik_last_error());
        return 1;
    }
    double q[N * DOF];
    int32_t status[N];
    int32_t rc = antik_solve(solver, poses, N, 16, NULL, 1, q, status, NULL, NULL);
    for (int p = 0; rc == ANTIK_CODE_OK && p < N; p++)
        printf("pose %d: status %d, q1 %.4f\n", p, status[p], q[p * DOF]);

    double seed[DOF] = {0.15, -0.35, 0.25, 0.25, 0.45, -0.05}, q1[DOF];
    rc = antik_position_ik(solver, poses, 16, seed, q1); /* MoveIt's getPositionIK */
    if (rc != ANTIK_CODE_OK) fprintf(stderr, "position_ik: %d %s\n", rc, antik_last_error());
    else printf("nearest the seed: q1 %.4f\n", q1[0]);
    antik_solver_free(solver);
    antik_robot_free(robot);
    return rc == ANTIK_CODE_OK ? 0 : 1;
}
