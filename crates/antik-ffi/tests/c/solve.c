/* The C ABI from C: the bundled PUMA 560 poses solved in one batch, every converged
 * solution checked by this file's own FK from the published DH table (Corke &
 * Armstrong-Hélouvry, as antik's built-in), MoveIt's position and search IK, and
 * the error paths (a bad URDF, NaN poses, a zero timeout, NULL pointers), and
 * sphere models and clearances.
 * Usage: solve POSES.csv [N]   (the first N poses; all by default). Exits 0 when
 * every check holds, 1 otherwise, printing what failed. */
#include "antik.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static int failures = 0;
#define CHECK(cond, ...)                                              \
    do {                                                              \
        if (!(cond)) {                                                \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);      \
            fprintf(stderr, __VA_ARGS__);                             \
            fprintf(stderr, "\n");                                    \
            failures++;                                               \
        }                                                             \
    } while (0)

/* The PUMA 560, standard DH: d, a, alpha a joint (theta = q). */
static const double DH[6][3] = {
    {0.672, 0.0, M_PI / 2},   {0.0, 0.4318, 0.0}, {0.15005, 0.0203, -M_PI / 2},
    {0.4318, 0.0, M_PI / 2},  {0.0, 0.0, -M_PI / 2}, {0.0, 0.0, 0.0},
};

static void matmul(const double a[16], const double b[16], double out[16]) {
    double t[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            t[4 * i + j] = 0;
            for (int k = 0; k < 4; k++) t[4 * i + j] += a[4 * i + k] * b[4 * k + j];
        }
    memcpy(out, t, sizeof t);
}

/* Rz(q)·Tz(d)·Tx(a)·Rx(alpha), chained: the tool pose, row-major 4×4. */
static void fk(const double q[6], double t[16]) {
    double acc[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (int j = 0; j < 6; j++) {
        double d = DH[j][0], a = DH[j][1], al = DH[j][2];
        double ct = cos(q[j]), st = sin(q[j]), ca = cos(al), sa = sin(al);
        double m[16] = {ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st,
                        0,  sa,       ca,      d,      0,  0,       0,        1};
        matmul(acc, m, acc);
    }
    memcpy(t, acc, sizeof acc);
}

/* A pose x y z qw qx qy qz as a row-major 4×4 matrix. */
static void quat_matrix(const double p[7], double t[16]) {
    double w = p[3], x = p[4], y = p[5], z = p[6];
    double n = sqrt(w * w + x * x + y * y + z * z);
    w /= n, x /= n, y /= n, z /= n;
    double m[16] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), p[0],
                    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), p[1],
                    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), p[2],
                    0, 0, 0, 1};
    memcpy(t, m, sizeof m);
}

/* Position and rotation errors of `a` against `t`. */
static void errors(const double a[16], const double t[16], double* pos, double* rot) {
    double dx = a[3] - t[3], dy = a[7] - t[7], dz = a[11] - t[11];
    *pos = sqrt(dx * dx + dy * dy + dz * dz);
    double tr = 0; /* trace of Aᵀ·T */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) tr += a[4 * k + i] * t[4 * k + i];
    double c = (tr - 1) / 2;
    *rot = acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static size_t read_poses(const char* path, double** out, size_t max) {
    FILE* f = fopen(path, "r");
    if (!f) return 0;
    char line[1024];
    size_t n = 0, cap = 1024;
    double* p = malloc(cap * 7 * sizeof(double));
    if (!fgets(line, sizeof line, f)) { fclose(f); free(p); return 0; } /* the header */
    while (n < max && fgets(line, sizeof line, f)) {
        char* c = strchr(line, ',');
        if (!c) continue;
        if (n == cap) p = realloc(p, (cap *= 2) * 7 * sizeof(double));
        double* r = p + 7 * n;
        if (sscanf(c + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", r, r + 1, r + 2, r + 3, r + 4, r + 5, r + 6) == 7) n++;
    }
    fclose(f);
    *out = p;
    return n;
}

static void error_paths(AntikSolver* solver) {
    CHECK(antik_robot_builtin("no-such-arm") == NULL, "an unknown robot gave a handle");
    CHECK(antik_last_error() != NULL && strstr(antik_last_error(), "no-such-arm"), "no message naming it");
    AntikRobot* bad = antik_robot_from_urdf_string("<robot name='x'><link name=", NULL, NULL);
    CHECK(bad == NULL, "a broken URDF gave a robot");
    CHECK(antik_last_error() != NULL, "a broken URDF left no message");
    CHECK(antik_last_error_code() == ANTIK_CODE_BAD_INPUT, "a broken URDF is code %d", antik_last_error_code());
    CHECK(antik_robot_from_toml(NULL) == NULL, "NULL path");
    /* NaN poses: the pose is invalid, the call succeeds. */
    double poses[14] = {NAN, 0, 0.5, 1, 0, 0, 0, 0.3, -0.2, 0.6, 1, 0, 0, 0};
    double q[12];
    int32_t status[2];
    int32_t rc = antik_solve(solver, poses, 2, 7, NULL, 1, q, status, NULL, NULL);
    CHECK(rc == ANTIK_CODE_OK, "antik_solve with a NaN pose returned %d", rc);
    CHECK(status[0] == ANTIK_STATUS_INVALID, "a NaN pose has status %d", status[0]);
    CHECK(isnan(q[0]), "a NaN pose has joints");
    CHECK(antik_solve(solver, poses, 2, 5, NULL, 1, q, status, NULL, NULL) == ANTIK_CODE_INVALID_ARGUMENT,
          "a pose width of 5 was taken");
    CHECK(antik_solve(solver, NULL, 2, 7, NULL, 1, q, status, NULL, NULL) == ANTIK_CODE_INVALID_ARGUMENT,
          "NULL poses were taken");
    CHECK(antik_solve_closest(solver, poses, 2, 7, NULL, 1, q, status, NULL, NULL) == ANTIK_CODE_INVALID_ARGUMENT,
          "closest without seeds was taken");
    double seed[6] = {0.1, 0.2, -0.3, 0.1, 0.4, 0.2};
    double pose[7] = {0.3, -0.2, 0.6, 1, 0, 0, 0};
    CHECK(antik_search_ik(solver, pose, 7, seed, 0.0, NULL, q) == ANTIK_CODE_INVALID_ARGUMENT,
          "a zero timeout was taken");
    CHECK(antik_last_error() && strstr(antik_last_error(), "timeout"), "the message does not name the timeout");
    double nan_seed[6] = {NAN, 0, 0, 0, 0, 0};
    CHECK(antik_position_ik(solver, pose, 7, nan_seed, q) == ANTIK_CODE_INVALID_ARGUMENT,
          "a NaN seed was taken");
    /* A seed outside the limits is a start: clamped, not refused. */
    double far_seed[6] = {99, 0, 0, 0, 0, 0};
    CHECK(antik_position_ik(solver, pose, 7, far_seed, q) != ANTIK_CODE_INVALID_ARGUMENT,
          "a seed outside the limits was refused: %s", antik_last_error());
    CHECK(antik_solver_new(NULL, NULL) == NULL, "a solver without a robot");
    antik_robot_free(NULL);
    antik_solver_free(NULL);
    antik_collision_free(NULL);
}

/* MoveIt's other inputs: an SRDF (self-collision alone), package folders, the
 * fit's error, a held joint. */
static void moveit_inputs(void) {
    AntikRobot* urdf = antik_robot_from_urdf("data/robots/puma560.urdf", "link0", "tool");
    CHECK(urdf != NULL, "the PUMA URDF: %s", antik_last_error());
    if (!urdf) return;
    char srdf[128];
    snprintf(srdf, sizeof srdf, "/tmp/antik-ffi-test-%ld.srdf", (long)getpid());
    FILE* f = fopen(srdf, "w");
    CHECK(f != NULL, "cannot write %s", srdf);
    if (!f) return;
    fputs("<robot name='puma560'><disable_collisions link1='link1' link2='link3' reason='Never'/></robot>\n", f);
    fclose(f);
    const char* pk[2] = {"puma=data/robots/puma", "puma=data/robots/puma"};
    AntikCollision* c = antik_collision_from_files_ex(urdf, NULL, NULL, srdf, pk, 1, 0.03);
    CHECK(c != NULL, "an SRDF alone with a package folder: %s", antik_last_error());
    AntikSolverOptions o = antik_solver_options_default();
    o.collision = c;
    AntikSolver* s = antik_solver_new(urdf, &o);
    CHECK(s != NULL, "a solver with self-collision alone: %s", antik_last_error());
    antik_solver_free(s);
    antik_collision_free(c);
    CHECK(antik_collision_from_files_ex(urdf, NULL, NULL, srdf, pk, 2, 0) == NULL, "a package named twice");
    CHECK(strstr(antik_last_error(), "given twice"), "%s", antik_last_error());
    const char* missing[1] = {"puma=/no/such/folder"};
    CHECK(antik_collision_from_files_ex(urdf, NULL, NULL, srdf, missing, 1, 0) == NULL, "a missing folder");
    CHECK(antik_collision_from_files_ex(urdf, NULL, NULL, NULL, NULL, 0, 0) == NULL, "nothing at all");
    CHECK(antik_collision_from_files_ex(urdf, NULL, NULL, srdf, NULL, 0, -1) == NULL, "a negative error");
    CHECK(strstr(antik_last_error(), "max_error"), "%s", antik_last_error());
    /* The PUMA has no joint beside its chain to hold. */
    CHECK(antik_robot_with_hold(urdf, "finger", 0.01) == NULL, "a hold of a joint it lacks");
    CHECK(strstr(antik_last_error(), "beside the chain"), "%s", antik_last_error());
    remove(srdf);
    antik_robot_free(urdf);
}

/* Arguments a careless or hostile host passes: every one refused with a code and a
 * message naming it (nothing on stderr: run.sh checks), none crashing. */
/* antik_sample: poses that are the FK of their joints (the test's own FK), inside the
 * limits, the same for the same seed, and every one solved. */
static void sampled(AntikRobot* robot) {
    enum { S = 16, DOF = 6 };
    double poses[S * 7], again[S * 7], q[S * DOF], lim[2 * DOF];
    CHECK(antik_sample(robot, S, 9, poses, q) == ANTIK_CODE_OK, "antik_sample: %s", antik_last_error());
    CHECK(antik_sample(robot, S, 9, again, NULL) == ANTIK_CODE_OK, "antik_sample without q");
    CHECK(memcmp(poses, again, sizeof poses) == 0, "the same seed gave other poses");
    CHECK(antik_robot_limits(robot, lim) == ANTIK_CODE_OK, "limits");
    for (int k = 0; k < S; k++) {
        double t[16], m[16], pos, rot;
        fk(&q[k * DOF], t);
        quat_matrix(&poses[k * 7], m);
        errors(m, t, &pos, &rot);
        /* (the rotation error is an acos: about 1e-8 where the rotations agree) */
        CHECK(pos < 1e-9 && rot < 1e-7, "sample %d is not the FK of its joints (%g, %g)", k, pos, rot);
        for (int j = 0; j < DOF; j++)
            CHECK(q[k * DOF + j] >= lim[2 * j] && q[k * DOF + j] <= lim[2 * j + 1], "sample %d outside the limits", k);
    }
    AntikSolverOptions o = antik_solver_options_default();
    o.backend = ANTIK_BACKEND_CPU;
    AntikSolver* s = antik_solver_new(robot, &o);
    double x[S * DOF];
    int32_t status[S];
    CHECK(antik_solve(s, poses, S, 7, NULL, 1, x, status, NULL, NULL) == ANTIK_CODE_OK, "solve the samples");
    for (int k = 0; k < S; k++) CHECK(status[k] == ANTIK_STATUS_CONVERGED, "sample %d not solved", k);
    antik_solver_free(s);
    CHECK(antik_sample(NULL, 1, 0, poses, q) == ANTIK_CODE_INVALID_ARGUMENT, "a NULL robot");
    CHECK(antik_sample(robot, 1, 0, NULL, q) == ANTIK_CODE_INVALID_ARGUMENT, "NULL poses");
}

static void hostile_args(AntikRobot* robot, AntikSolver* solver) {
    AntikSolverOptions o = antik_solver_options_default();
    int32_t prefers[3] = {5, 42, -1};
    for (int i = 0; i < 3; i++) {
        o = antik_solver_options_default();
        o.prefer = prefers[i];
        CHECK(antik_solver_new(robot, &o) == NULL, "prefer %d gave a solver", prefers[i]);
        CHECK(antik_last_error_code() == ANTIK_CODE_INVALID_ARGUMENT && strstr(antik_last_error(), "prefer"),
              "prefer %d: %d %s", prefers[i], antik_last_error_code(), antik_last_error());
    }
    o = antik_solver_options_default();
    o.backend = 7;
    CHECK(antik_solver_new(robot, &o) == NULL, "backend 7 gave a solver");
    CHECK(strstr(antik_last_error(), "backend"), "backend 7: %s", antik_last_error());
    double seed[6] = {0.1, 0.2, -0.3, 0.1, 0.4, 0.2}, pose[7] = {0.3, -0.2, 0.6, 1, 0, 0, 0}, q[6];
    double timeouts[3] = {1e300, 1e19, 1e10};
    for (int i = 0; i < 3; i++) {
        CHECK(antik_search_ik(solver, pose, 7, seed, timeouts[i], NULL, q) == ANTIK_CODE_INVALID_ARGUMENT,
              "timeout %g was taken", timeouts[i]);
        CHECK(strstr(antik_last_error(), "timeout_s") && !strstr(antik_last_error(), "budget_ms"),
              "timeout %g: %s", timeouts[i], antik_last_error());
    }
    /* Sizes whose byte counts overflow: refused before any array is made. */
    size_t huge = SIZE_MAX / 16;
    int32_t status[1];
    CHECK(antik_solve(solver, pose, huge, 16, NULL, 1, q, status, NULL, NULL) == ANTIK_CODE_INVALID_ARGUMENT,
          "n = SIZE_MAX/16 was taken");
    CHECK(antik_fk(robot, seed, huge, q) == ANTIK_CODE_INVALID_ARGUMENT, "fk of n = SIZE_MAX/16 was taken");
    /* MoveIt's seed, the current state, a hair above a limit: solved. */
    double lim[12], target[16], hair[6] = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1}, x[6];
    antik_robot_limits(robot, lim);
    CHECK(antik_fk(robot, hair, 1, target) == ANTIK_CODE_OK, "fk");
    hair[3] = lim[2 * 3 + 1] + 1e-9;
    int32_t rc = antik_position_ik(solver, target, 16, hair, x);
    CHECK(rc == ANTIK_CODE_OK, "a seed 1e-9 above a limit: %d %s", rc, antik_last_error());
    rc = antik_search_ik(solver, target, 16, hair, 0.5, NULL, x);
    CHECK(rc == ANTIK_CODE_OK, "search_ik, a seed 1e-9 above a limit: %d %s", rc, antik_last_error());
    for (int j = 0; j < 6; j++)
        CHECK(x[j] >= lim[2 * j] && x[j] <= lim[2 * j + 1], "joint %d of the answer outside its limits", j);
    /* Another robot's spheres, its links named alike: refused. */
    AntikRobot* ur5 = antik_robot_builtin("ur5");
    AntikCollision* c = antik_collision_from_files(ur5, "data/robots/ur5_spheres.yml", NULL);
    CHECK(c != NULL, "ur5 spheres: %s", antik_last_error());
    o = antik_solver_options_default();
    o.collision = c;
    CHECK(antik_solver_new(robot, &o) == NULL, "a PUMA solver took the UR5's spheres");
    CHECK(antik_last_error() && strstr(antik_last_error(), "another robot"), "%s", antik_last_error());
    antik_collision_free(c);
    antik_robot_free(ur5);
    moveit_inputs();
    sampled(robot);
}

/* antik_spheres and antik_clearance: the file `antik spheres` writes (its comment
 * names the command), read back as a collision model; clearances consistent with
 * the collision-free flags and deterministic; bad options refused by name. */
static void spheres_and_clearance(void) {
    AntikRobot* urdf = antik_robot_from_urdf("data/robots/puma560.urdf", "link0", "tool");
    CHECK(urdf != NULL, "the PUMA URDF: %s", antik_last_error());
    if (!urdf) return;
    char* yaml = antik_spheres(urdf, "links", 0.05, 0, NULL, NULL, 0, 200);
    CHECK(yaml != NULL, "antik_spheres: %s", antik_last_error());
    if (!yaml) return;
    const char* head = "# antik spheres --robot data/robots/puma560.urdf --from links --radius 0.05 "
                       "--samples 200: spheres along the\n";
    CHECK(strncmp(yaml, head, strlen(head)) == 0, "the comment: %.120s", yaml);
    CHECK(strstr(yaml, "collision_spheres:") != NULL, "no collision_spheres");
    char path[128];
    snprintf(path, sizeof path, "/tmp/antik-ffi-spheres-%ld.yml", (long)getpid());
    FILE* f = fopen(path, "w");
    CHECK(f != NULL, "cannot write %s", path);
    if (!f) return;
    fputs(yaml, f);
    fclose(f);
    antik_string_free(yaml);
    antik_string_free(NULL);
    AntikCollision* c = antik_collision_from_files(urdf, path, "data/worlds/ten_boxes.yml");
    CHECK(c != NULL, "the written spheres as a model: %s", antik_last_error());
    remove(path);
    if (!c) return;
    enum { N = 64 };
    double q[N * 6], d[N], d2[N];
    uint8_t free_[N];
    double lim[12];
    antik_robot_limits(urdf, lim);
    unsigned s = 7;
    for (int i = 0; i < N * 6; i++) {
        s = s * 1103515245u + 12345u;
        int j = i % 6;
        q[i] = lim[2 * j] + (lim[2 * j + 1] - lim[2 * j]) * ((s >> 8) & 0xffff) / 65535.0;
    }
    CHECK(antik_clearance(c, urdf, q, N, d, free_) == ANTIK_CODE_OK, "antik_clearance: %s", antik_last_error());
    CHECK(antik_clearance(c, urdf, q, N, d2, NULL) == ANTIK_CODE_OK, "antik_clearance, no flags");
    CHECK(memcmp(d, d2, sizeof d) == 0, "antik_clearance is not deterministic");
    int hits = 0;
    for (int i = 0; i < N; i++) {
        /* Spheres along the links carry no buffers: free is a clearance of at least 0. */
        CHECK(isfinite(d[i]) && free_[i] == (d[i] >= 0), "vector %d: clearance %g, free %d", i, d[i], free_[i]);
        hits += !free_[i];
    }
    CHECK(hits > 0 && hits < N, "%d of %d collide: both kinds are checked", hits, N);
    q[6 + 2] = NAN;
    CHECK(antik_clearance(c, urdf, q, 2, d, free_) == ANTIK_CODE_INVALID_ARGUMENT, "a NaN joint");
    CHECK(strstr(antik_last_error(), "q row 1"), "%s", antik_last_error());
    CHECK(antik_clearance(NULL, urdf, q, 1, d, NULL) != ANTIK_CODE_OK, "a NULL model");
    antik_collision_free(c);
    /* Bad options, each named. */
    CHECK(antik_spheres(urdf, "links", -1, 0, NULL, NULL, 0, 0) == NULL, "a negative radius");
    CHECK(strstr(antik_last_error(), "radius"), "%s", antik_last_error());
    CHECK(antik_spheres(urdf, "mesh", 0, 0, NULL, NULL, 0, 0) == NULL, "an unknown source");
    CHECK(strstr(antik_last_error(), "source"), "%s", antik_last_error());
    CHECK(antik_spheres(urdf, "links", 0, 0, "x.srdf", NULL, 0, 0) == NULL, "an SRDF with links");
    CHECK(strstr(antik_last_error(), "srdf"), "%s", antik_last_error());
    CHECK(antik_spheres(NULL, NULL, 0, 0, NULL, NULL, 0, 0) == NULL, "a NULL robot");
    /* A tool frame 0.1 along the tip's z: FK moves by the tip's z column. */
    double pose[7] = {0, 0, 0.1, 1, 0, 0, 0}, q6[6] = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1}, t0[16], t1[16];
    AntikRobot* tool = antik_robot_with_tool(urdf, "tool", pose);
    CHECK(tool != NULL, "with_tool: %s", antik_last_error());
    if (tool) {
        CHECK(antik_fk(urdf, q6, 1, t0) == ANTIK_CODE_OK && antik_fk(tool, q6, 1, t1) == ANTIK_CODE_OK, "fk");
        for (int i = 0; i < 3; i++)
            CHECK(fabs(t1[4 * i + 3] - (t0[4 * i + 3] + 0.1 * t0[4 * i + 2])) < 1e-12, "tool row %d", i);
        antik_robot_free(tool);
    }
    CHECK(antik_robot_with_tool(urdf, "link1", pose) == NULL, "a tool on link1");
    CHECK(strstr(antik_last_error(), "tool link1"), "%s", antik_last_error());
    antik_robot_free(urdf);
}

int main(int argc, char** argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s POSES.csv [N]\n", argv[0]);
        return 2;
    }
    size_t max = argc > 2 ? (size_t)atol(argv[2]) : (size_t)-1;
    double* poses = NULL;
    size_t n = read_poses(argv[1], &poses, max);
    CHECK(n > 0, "no poses read from %s", argv[1]);
    printf("antik %s, %zu poses\n", antik_version(), n);
    AntikRobot* robot = antik_robot_builtin("puma560");
    CHECK(robot != NULL, "puma560: %s", antik_last_error());
    if (!robot) return 1;
    size_t dof = antik_robot_dof(robot);
    CHECK(dof == 6, "dof %zu", dof);
    /* The library's FK equals this file's. */
    double q0[6] = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1}, a[16], b[16];
    CHECK(antik_fk(robot, q0, 1, a) == ANTIK_CODE_OK, "fk");
    fk(q0, b);
    for (int i = 0; i < 16; i++) CHECK(fabs(a[i] - b[i]) < 1e-12, "fk entry %d: %g vs %g", i, a[i], b[i]);

    AntikSolverOptions opts = antik_solver_options_default();
    AntikSolver* solver = antik_solver_new(robot, &opts);
    CHECK(solver != NULL, "solver: %s", antik_last_error());
    if (!solver) return 1;
    double* q = malloc(n * dof * sizeof(double));
    int32_t* status = malloc(n * sizeof(int32_t));
    double* pe = malloc(n * sizeof(double));
    double t0 = now();
    int32_t rc = antik_solve(solver, poses, n, 7, NULL, 1, q, status, pe, NULL);
    double secs = now() - t0;
    CHECK(rc == ANTIK_CODE_OK, "antik_solve: %d %s", rc, antik_last_error());
    size_t ok = 0;
    for (size_t p = 0; p < n; p++) {
        if (status[p] != ANTIK_STATUS_CONVERGED) continue;
        double t[16], r[16], pos, rot;
        quat_matrix(poses + 7 * p, t);
        fk(q + dof * p, r);
        errors(r, t, &pos, &rot);
        CHECK(pos <= 1e-5 * (1 + 1e-6) && rot <= 1e-4 * (1 + 1e-6), "pose %zu: converged, yet %g m %g rad off",
              p, pos, rot);
        ok++;
    }
    printf("batch: %zu of %zu converged, checked by this file's FK; %.0f poses/s\n", ok, n, n / secs);
    CHECK(ok * 100 >= n * 99, "only %zu of %zu converged", ok, n);

    /* getPositionIK: nearest the seed, deterministic. */
    double seed[6] = {0.15, -0.35, 0.25, 0.25, 0.45, -0.05}, target[16], x[6], y[6];
    fk(q0, target);
    rc = antik_position_ik(solver, target, 16, seed, x);
    CHECK(rc == ANTIK_CODE_OK, "position_ik: %d %s", rc, antik_last_error());
    CHECK(antik_position_ik(solver, target, 16, seed, y) == ANTIK_CODE_OK, "position_ik again");
    CHECK(memcmp(x, y, sizeof x) == 0, "position_ik is not deterministic");
    double d = 0;
    for (int j = 0; j < 6; j++) d += (x[j] - q0[j]) * (x[j] - q0[j]);
    CHECK(sqrt(d) < 1e-3, "position_ik returned another branch (%g rad from the sampled joints)", sqrt(d));

    /* searchPositionIK: within the consistency limits, in time. */
    double limits[6] = {0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
    t0 = now();
    rc = antik_search_ik(solver, target, 16, seed, 0.5, limits, x);
    double took = now() - t0;
    CHECK(rc == ANTIK_CODE_OK, "search_ik: %d %s", rc, antik_last_error());
    for (int j = 0; j < 6; j++) CHECK(fabs(x[j] - seed[j]) <= 0.2 + 1e-12, "joint %d outside the limits", j);
    /* Under valgrind (ANTIK_NO_TIMING=1) times say nothing. */
    int timing = getenv("ANTIK_NO_TIMING") == NULL;
    CHECK(!timing || took < 1.05, "search_ik took %g s of a 0.5 s timeout", took);
    /* Limits that exclude every solution: the timeout, honoured. */
    double tight[6] = {0.01, 0.01, 0.01, 0.01, 0.01, 0.01};
    double far[6] = {1.0, -0.4, 0.3, 0.2, 0.5, -0.1};
    t0 = now();
    rc = antik_search_ik(solver, target, 16, far, 0.05, tight, x);
    took = now() - t0;
    CHECK(rc == ANTIK_CODE_TIMEOUT, "search_ik with no solution returned %d", rc);
    /* It returns at the timeout, within 10 %: no attempt starts that could not end
     * by it (the time left less the largest overrun an attempt has had, and never
     * in its last 0.2 %), so it may end a little early; the 10 % bound is measured
     * over 1000 calls by scripts/ffi_tables.sh; a loaded machine may be late here. */
    CHECK(took >= 0.05 * 0.9 && (!timing || took < 0.15), "a 0.05 s timeout took %g s", took);

    error_paths(solver);
    hostile_args(robot, solver);
    spheres_and_clearance();
    antik_solver_free(solver);
    antik_robot_free(robot);
    free(q);
    free(status);
    free(pe);
    free(poses);
    if (failures) fprintf(stderr, "%d checks failed\n", failures);
    else printf("every check holds\n");
    return failures ? 1 : 0;
}
