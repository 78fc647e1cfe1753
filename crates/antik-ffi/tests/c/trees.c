/* Several targets from C: a two-arm robot on a turning torso (a URDF given as text),
 * both hands' positions solved together through antik_solve_targets, every
 * converged row checked by this file's own FK, the joints' names in the URDF's
 * order, and the error paths (a link the robot lacks, a relative target on one
 * link, NULL pointers). Exits 0 when every check holds, 1 otherwise. */
#include "antik.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

#define JOINT(name, parent, child, xyz)                                                   \
    "<joint name=\"" name "\" type=\"revolute\"><parent link=\"" parent "\"/>"            \
    "<child link=\"" child "\"/><origin xyz=\"" xyz "\"/><axis xyz=\"0 0 1\"/>"           \
    "<limit lower=\"-2.5\" upper=\"2.5\" effort=\"1\" velocity=\"1\"/></joint>"
#define FIXED(name, parent, child, xyz)                                                   \
    "<joint name=\"" name "\" type=\"fixed\"><parent link=\"" parent "\"/>"               \
    "<child link=\"" child "\"/><origin xyz=\"" xyz "\"/></joint>"

static const char *URDF =
    "<robot name=\"two_arms\">"
    "<link name=\"base\"/><link name=\"torso\"/><link name=\"l1\"/><link name=\"l2\"/>"
    "<link name=\"ltip\"/><link name=\"r1\"/><link name=\"r2\"/><link name=\"rtip\"/>"
    JOINT("torso_yaw", "base", "torso", "0 0 0.5")
    JOINT("l_shoulder", "torso", "l1", "0 0.2 0")
    JOINT("l_elbow", "l1", "l2", "0.3 0 0")
    FIXED("l_hand", "l2", "ltip", "0.25 0 0")
    JOINT("r_shoulder", "torso", "r1", "0 -0.2 0")
    JOINT("r_elbow", "r1", "r2", "0.3 0 0")
    FIXED("r_hand", "r2", "rtip", "0.25 0 0")
    "</robot>";

/* This file's own FK: the hand of the arm at `side` (+0.2 left, -0.2 right). */
static void hand(double yaw, double s, double e, double side, double out[3]) {
    double x = 0.0, y = side;
    /* In the torso's frame: shoulder at (0, side), links of 0.3 and 0.25. */
    x += 0.3 * cos(s) + 0.25 * cos(s + e);
    y += 0.3 * sin(s) + 0.25 * sin(s + e);
    out[0] = cos(yaw) * x - sin(yaw) * y;
    out[1] = sin(yaw) * x + cos(yaw) * y;
    out[2] = 0.5;
}

int main(void) {
    AntikTree *tree = antik_tree_from_urdf_string(URDF);
    CHECK(tree != NULL, "tree: %s", antik_last_error());
    if (!tree) return 1;
    CHECK(antik_tree_dof(tree) == 5, "dof %zu", antik_tree_dof(tree));
    const char *want[5] = {"torso_yaw", "l_shoulder", "l_elbow", "r_shoulder", "r_elbow"};
    for (size_t i = 0; i < 5; i++) {
        const char *n = antik_tree_joint_name(tree, i);
        CHECK(n && strcmp(n, want[i]) == 0, "joint %zu: %s", i, n ? n : "NULL");
    }
    CHECK(antik_tree_joint_name(tree, 5) == NULL, "joint 5 exists");

    const char *labels[2] = {"ltip", "rtip"};
    const unsigned char whole[2] = {0, 0};
    AntikTargetOptions opts = antik_target_options_default();
    AntikTargetSolver *solver = antik_target_solver_new(tree, labels, whole, 2, &opts);
    CHECK(solver != NULL, "solver: %s", antik_last_error());
    if (!solver) return 1;

    enum { ROWS = 200 };
    double *poses = malloc(sizeof(double) * ROWS * 2 * 7);
    double *q = malloc(sizeof(double) * ROWS * 5);
    double *err = malloc(sizeof(double) * ROWS * 2 * 2);
    int *status = malloc(sizeof(int) * ROWS);
    srand(7);
    for (int r = 0; r < ROWS; r++) {
        double j[5];
        for (int k = 0; k < 5; k++) j[k] = -2.5 + 5.0 * rand() / (double)RAND_MAX;
        double p[3];
        hand(j[0], j[1], j[2], 0.2, p);
        double *row = poses + r * 14;
        row[0] = p[0], row[1] = p[1], row[2] = p[2], row[3] = 1, row[4] = row[5] = row[6] = 0;
        hand(j[0], j[3], j[4], -0.2, p);
        row[7] = p[0], row[8] = p[1], row[9] = p[2], row[10] = 1, row[11] = row[12] = row[13] = 0;
    }
    int rc = antik_solve_targets(solver, poses, ROWS, NULL, 0, q, status, err, NULL);
    CHECK(rc == 0, "solve: %d %s", rc, antik_last_error());
    int ok = 0;
    for (int r = 0; r < ROWS; r++) {
        if (status[r] != ANTIK_STATUS_CONVERGED) continue;
        ok++;
        const double *j = q + r * 5;
        for (int k = 0; k < 5; k++) CHECK(fabs(j[k]) <= 2.5, "row %d joint %d = %g outside", r, k, j[k]);
        double l[3], rr[3];
        hand(j[0], j[1], j[2], 0.2, l);
        hand(j[0], j[3], j[4], -0.2, rr);
        for (int a = 0; a < 3; a++) {
            CHECK(fabs(l[a] - poses[r * 14 + a]) <= 1e-5, "row %d left axis %d", r, a);
            CHECK(fabs(rr[a] - poses[r * 14 + 7 + a]) <= 1e-5, "row %d right axis %d", r, a);
        }
        CHECK(err[r * 4] <= 1e-5 && err[r * 4 + 2] <= 1e-5, "row %d errors", r);
    }
    CHECK(ok >= ROWS * 995 / 1000, "%d of %d converged", ok, ROWS);
    printf("trees: %d of %d rows converged, both hands checked by this file's FK\n", ok, ROWS);

    /* Error paths, each naming what is wrong. */
    const char *bad[1] = {"nope"};
    CHECK(antik_target_solver_new(tree, bad, whole, 1, NULL) == NULL, "unknown link accepted");
    CHECK(strstr(antik_last_error(), "nope") != NULL, "%s", antik_last_error());
    const char *same[1] = {"ltip@ltip"};
    CHECK(antik_target_solver_new(tree, same, whole, 1, NULL) == NULL, "ltip@ltip accepted");
    CHECK(strstr(antik_last_error(), "two different links") != NULL, "%s", antik_last_error());
    CHECK(antik_solve_targets(solver, NULL, ROWS, NULL, 0, q, status, NULL, NULL) < 0, "NULL poses");
    poses[3] = 2.0; /* not a unit quaternion */
    CHECK(antik_solve_targets(solver, poses, 1, NULL, 0, q, status, NULL, NULL) < 0, "bad quaternion");
    CHECK(strstr(antik_last_error(), "row 0") != NULL, "%s", antik_last_error());
    CHECK(antik_tree_from_urdf_string("<robot") == NULL, "bad URDF accepted");

    antik_target_solver_free(solver);
    antik_tree_free(tree);
    free(poses), free(q), free(err), free(status);
    if (failures) fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
