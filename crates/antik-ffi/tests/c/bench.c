/* The C ABI's speed and timeouts (scripts/ffi_tables.sh):
 *   bench solve POSES.csv REPEATS   the batch solve of every pose of the file, the
 *                                   median of REPEATS runs, in poses/s;
 *   bench timeout CALLS SECONDS     antik_search_ik on an unreachable pose, CALLS
 *                                   times with a timeout of SECONDS: the median, 99th
 *                                   percentile and largest of time / timeout;
 *   bench jitter CALLS SECONDS      the machine's own: a fixed computation of about
 *                                   SECONDS, CALLS times, the same ratios to its
 *                                   median (what a timeout cannot do better than). */
#include "antik.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void* a, const void* b) {
    double x = *(const double*)a, y = *(const double*)b;
    return (x > y) - (x < y);
}

static size_t read_poses(const char* path, double** out) {
    FILE* f = fopen(path, "r");
    if (!f) return 0;
    char line[1024];
    size_t n = 0, cap = 1024;
    double* p = malloc(cap * 7 * sizeof(double));
    if (!fgets(line, sizeof line, f)) { fclose(f); free(p); return 0; }
    /* The columns before `x` (id, and row where the file has it). */
    int skip = 0;
    for (char* c = line; *c && strncmp(c, "x,", 2) != 0; c++) skip += *c == ',';
    while (fgets(line, sizeof line, f)) {
        char* c = line;
        for (int k = 0; k < skip && c; k++) c = strchr(c, ',') ? strchr(c, ',') + 1 : NULL;
        if (!c) continue;
        c--;
        if (n == cap) p = realloc(p, (cap *= 2) * 7 * sizeof(double));
        double* r = p + 7 * n;
        if (sscanf(c + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", r, r + 1, r + 2, r + 3, r + 4, r + 5, r + 6) == 7) n++;
    }
    fclose(f);
    *out = p;
    return n;
}

int main(int argc, char** argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s solve POSES.csv REPEATS | timeout CALLS SECONDS\n", argv[0]);
        return 2;
    }
    AntikRobot* robot = antik_robot_builtin("puma560");
    AntikSolverOptions opts = antik_solver_options_default();
    AntikSolver* solver = antik_solver_new(robot, &opts);
    if (!solver) {
        fprintf(stderr, "%s\n", antik_last_error());
        return 1;
    }
    if (strcmp(argv[1], "solve") == 0) {
        double* poses = NULL;
        size_t n = read_poses(argv[2], &poses);
        int repeats = atoi(argv[3]);
        double* q = malloc(n * 6 * sizeof(double));
        int32_t* status = malloc(n * sizeof(int32_t));
        double* t = malloc(repeats * sizeof(double));
        size_t ok = 0;
        for (int r = 0; r < repeats; r++) {
            double t0 = now();
            if (antik_solve(solver, poses, n, 7, NULL, 1, q, status, NULL, NULL) != 0) return 1;
            t[r] = now() - t0;
        }
        for (size_t p = 0; p < n; p++) ok += status[p] == ANTIK_STATUS_CONVERGED;
        qsort(t, repeats, sizeof(double), cmp);
        printf("c solve: %zu poses, %zu converged, median %.4f s, %.0f poses/s\n", n, ok, t[repeats / 2],
               n / t[repeats / 2]);
    } else if (strcmp(argv[1], "jitter") == 0) {
        int calls = atoi(argv[2]);
        double secs = atof(argv[3]);
        double* r = malloc(calls * sizeof(double));
        volatile double x = 1.0;
        long steps = 1000;
        for (;;) { /* as many steps as take `secs` */
            double t0 = now();
            for (long i = 0; i < steps; i++) x = x * 1.0000001 + 1e-9;
            if (now() - t0 >= secs) break;
            steps *= 2;
        }
        for (int k = 0; k < calls; k++) {
            double t0 = now();
            for (long i = 0; i < steps; i++) x = x * 1.0000001 + 1e-9;
            r[k] = now() - t0;
        }
        qsort(r, calls, sizeof(double), cmp);
        double m = r[calls / 2];
        printf("c jitter %.4f s: %d runs of a fixed computation; time / median: p99 %.3f, max %.3f\n",
               m, calls, r[calls * 99 / 100] / m, r[calls - 1] / m);
    } else {
        int calls = atoi(argv[2]);
        double timeout = atof(argv[3]);
        double pose[7] = {5.0, 0.0, 0.5, 1, 0, 0, 0}; /* 5 m away: out of reach */
        double seed[6] = {0.1, -0.4, 0.3, 0.2, 0.5, -0.1}, q[6];
        double* r = malloc(calls * sizeof(double));
        int timeouts = 0;
        for (int k = 0; k < calls; k++) {
            double t0 = now();
            timeouts += antik_search_ik(solver, pose, 7, seed, timeout, NULL, q) == ANTIK_CODE_TIMEOUT;
            r[k] = (now() - t0) / timeout;
        }
        qsort(r, calls, sizeof(double), cmp);
        printf("c timeout %.4f s: %d calls, %d timed out; time / timeout: min %.3f, median %.3f, p99 %.3f, max %.3f\n",
               timeout, calls, timeouts, r[0], r[calls / 2], r[calls * 99 / 100], r[calls - 1]);
    }
    antik_solver_free(solver);
    antik_robot_free(robot);
    return 0;
}
