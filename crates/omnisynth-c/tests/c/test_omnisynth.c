/*
 * The C ABI of omnisynth exercised from C: normal use and every error path
 * (NULL pointers, NaN and infinite poses, a goal too far, a missing, a
 * garbage, a bit-flipped and a truncated table file, too-small buffers), and
 * every table entry point refusing what the solver refuses.
 * crates/omnisynth-c/ci.sh compiles it with -std=c11 -Wall -Wextra -Werror
 * and runs it under valgrind.
 *
 * usage: test_omnisynth TABLE.omt SCRATCH_DIR
 */
#include "omnisynth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* PI is POSIX, not C11. */
static const double PI = 3.14159265358979323846;

static int passed = 0;
static int failed = 0;

#define CHECK(cond)                                                              \
    do {                                                                         \
        if (cond) {                                                              \
            passed++;                                                            \
        } else {                                                                 \
            failed++;                                                            \
            fprintf(stderr, "%s:%d: CHECK failed: %s (last error: %s)\n",        \
                    __FILE__, __LINE__, #cond, omnisynth_last_error());          \
        }                                                                        \
    } while (0)

/* A status check that also wants a non-empty message. */
#define CHECK_ERR(expr, code)                                                    \
    do {                                                                         \
        int rc_ = (expr);                                                        \
        CHECK(rc_ == (code));                                                    \
        CHECK(strlen(omnisynth_last_error()) > 0);                               \
    } while (0)

static omnisynth_pose pose(double x, double y, double theta) {
    omnisynth_pose p = {x, y, theta};
    return p;
}

static double angle_diff(double a, double b) {
    double d = fmod(a - b, 2.0 * PI);
    if (d > PI) d -= 2.0 * PI;
    if (d < -PI) d += 2.0 * PI;
    return d;
}

/*
 * Integrate wheel-speed segments from the identity, written here from the
 * kinematics (wheel i at heading theta + (i-1)*120 deg, rim speed v_i):
 * omega = (v1+v2+v3)/3, world velocity (-(2/3) sum sin(th+a_i) v_i,
 * (2/3) sum cos(th+a_i) v_i); each constant segment is an arc about its
 * instantaneous centre (or a straight line).
 */
static omnisynth_pose integrate(const double *seg, size_t n) {
    const double a[3] = {0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0};
    double x = 0.0, y = 0.0, th = 0.0;
    for (size_t k = 0; k < n; k++) {
        const double *v = seg + 4 * k;
        double h = v[3];
        double omega = (v[0] + v[1] + v[2]) / 3.0;
        double vx = 0.0, vy = 0.0;
        for (int i = 0; i < 3; i++) {
            vx -= (2.0 / 3.0) * sin(th + a[i]) * v[i];
            vy += (2.0 / 3.0) * cos(th + a[i]) * v[i];
        }
        if (fabs(omega) < 1e-12) {
            x += vx * h;
            y += vy * h;
        } else {
            double cx = x - vy / omega, cy = y + vx / omega;
            double s = sin(omega * h), c = cos(omega * h);
            double dx = x - cx, dy = y - cy;
            x = cx + c * dx - s * dy;
            y = cy + s * dx + c * dy;
            th += omega * h;
        }
    }
    return pose(x, y, th);
}

static int close_pose(omnisynth_pose a, omnisynth_pose b, double tol) {
    return fabs(a.x - b.x) < tol && fabs(a.y - b.y) < tol && fabs(angle_diff(a.theta, b.theta)) < tol;
}

static void test_solve(void) {
    omnisynth_pose origin = pose(0.0, 0.0, 0.0);
    omnisynth_pose goals[4] = {pose(3.0, 1.0, 0.5), pose(-2.0, 4.0, -2.5), pose(0.3, -0.2, 3.0),
                               pose(0.0, 0.0, 1.0)};
    for (int g = 0; g < 4; g++) {
        omnisynth_trajectory *t = NULL;
        CHECK(omnisynth_solve(origin, goals[g], &t) == OMNISYNTH_OK);
        CHECK(t != NULL);
        if (t == NULL) continue;
        double time = omnisynth_trajectory_time(t);
        CHECK(time > 0.0 && isfinite(time));
        size_t n = omnisynth_trajectory_segment_count(t);
        CHECK(n >= 1);
        double *buf = malloc(sizeof(double) * OMNISYNTH_SEGMENT_DOUBLES * n);
        CHECK(omnisynth_trajectory_segments(t, buf, n) == OMNISYNTH_OK);
        double sum = 0.0;
        for (size_t k = 0; k < n; k++) {
            for (int i = 0; i < 3; i++) CHECK(fabs(buf[4 * k + i]) <= 1.0 + 1e-12);
            CHECK(buf[4 * k + 3] >= 0.0);
            sum += buf[4 * k + 3];
        }
        CHECK(fabs(sum - time) < 1e-9);
        /* Independent integration reaches the goal. */
        CHECK(close_pose(integrate(buf, n), goals[g], 1e-6));
        free(buf);
        omnisynth_pose p;
        CHECK(omnisynth_trajectory_sample(t, time, &p) == OMNISYNTH_OK);
        CHECK(close_pose(p, goals[g], 1e-6));
        CHECK(omnisynth_trajectory_sample(t, 0.0, &p) == OMNISYNTH_OK);
        CHECK(close_pose(p, origin, 1e-12));
        CHECK(omnisynth_trajectory_end_pose(t, &p) == OMNISYNTH_OK);
        CHECK(close_pose(p, goals[g], 1e-6));
        CHECK(omnisynth_trajectory_start(t, &p) == OMNISYNTH_OK);
        CHECK(p.x == 0.0 && p.y == 0.0 && p.theta == 0.0);
        const char *fam = omnisynth_trajectory_family(t);
        CHECK(fam != NULL && (strcmp(fam, "spin") == 0 || strcmp(fam, "roll") == 0 ||
                              strcmp(fam, "shuffle") == 0 || strcmp(fam, "tangent") == 0));
        char structure[64];
        CHECK(omnisynth_trajectory_structure(t, structure, sizeof structure) == OMNISYNTH_OK);
        CHECK(strlen(structure) == n);
        omnisynth_trajectory_free(t);
    }
    /* A pure rotation is a spin of |theta|. */
    omnisynth_trajectory *spin = NULL;
    CHECK(omnisynth_solve(origin, pose(0.0, 0.0, 1.0), &spin) == OMNISYNTH_OK);
    CHECK(fabs(omnisynth_trajectory_time(spin) - 1.0) < 1e-12);
    CHECK(strcmp(omnisynth_trajectory_family(spin), "spin") == 0);
    omnisynth_trajectory_free(spin);
}

/* The time of goal g from the origin, and its segments in buf (NAN on failure). */
static double solve_time(omnisynth_pose g, double *buf, size_t cap, size_t *n) {
    omnisynth_trajectory *t = NULL;
    if (omnisynth_solve(pose(0.0, 0.0, 0.0), g, &t) != OMNISYNTH_OK) return NAN;
    double time = omnisynth_trajectory_time(t);
    *n = omnisynth_trajectory_segment_count(t);
    if (*n > cap || omnisynth_trajectory_segments(t, buf, *n) != OMNISYNTH_OK) time = NAN;
    omnisynth_trajectory_free(t);
    return time;
}

/*
 * Nearly pure rotations (issue 19): goals with |p| ~ 1e-10 came back a full
 * turn too slow or with no solution. Each is solved within the bounds
 * |theta| <= T <= |p| + |theta|, with the time of the reversed goal (to 5e-12
 * of the goal's size) and ends at the goal.
 */
static void test_nearly_pure_rotations(void) {
    omnisynth_pose goals[5] = {pose(2.7337779416138433e-10, -3.0348974847766556e-10, -2.0920365965222665),
                               pose(3.426193221678916e-10, -1.911342501518823e-10, -2.3180324552250964),
                               pose(1.207047428129344e-10, 3.334426205043659e-10, 1.357405993607422),
                               pose(-3.514418493838346e-10, 4.7352324209328285e-11, -1.357405993607422),
                               pose(1e-12, -2e-12, 3.0)};
    double buf[4 * 32];
    for (int g = 0; g < 5; g++) {
        omnisynth_pose q = goals[g];
        double p = hypot(q.x, q.y), th = fabs(q.theta), tol = 5e-12 * fmax(p, th);
        size_t n = 0;
        double time = solve_time(q, buf, 32, &n);
        CHECK(time >= th - tol && time <= p + th + tol);
        CHECK(close_pose(integrate(buf, n), q, 1e-9 * fmax(p, th)));
        double c = cos(q.theta), s = sin(q.theta);
        omnisynth_pose inv = pose(-(c * q.x + s * q.y), -(-s * q.x + c * q.y), -q.theta);
        CHECK(fabs(solve_time(inv, buf, 32, &n) - time) <= tol);
    }
}

static void test_solve_errors(void) {
    omnisynth_pose origin = pose(0.0, 0.0, 0.0);
    omnisynth_trajectory *t = (omnisynth_trajectory *)&passed; /* must be reset to NULL */
    CHECK_ERR(omnisynth_solve(origin, pose(NAN, 0.0, 0.0), &t), OMNISYNTH_ERR_NON_FINITE);
    CHECK(t == NULL);
    CHECK_ERR(omnisynth_solve(pose(0.0, NAN, 0.0), origin, &t), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_solve(origin, pose(1.0, 0.0, INFINITY), &t), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_solve(origin, pose(-INFINITY, 0.0, 0.0), &t), OMNISYNTH_ERR_NON_FINITE);
    CHECK(strstr(omnisynth_last_error(), "not finite") != NULL);
    CHECK_ERR(omnisynth_solve(origin, pose(5e6, 0.0, 0.0), &t), OMNISYNTH_ERR_TOO_FAR);
    CHECK(t == NULL);
    CHECK_ERR(omnisynth_solve(origin, pose(1.0, 1.0, 0.0), NULL), OMNISYNTH_ERR_NULL);

    /* NULL trajectories. */
    CHECK(isnan(omnisynth_trajectory_time(NULL)));
    CHECK(omnisynth_trajectory_segment_count(NULL) == 0);
    double buf[4 * 32];
    omnisynth_pose p;
    CHECK_ERR(omnisynth_trajectory_segments(NULL, buf, 32), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_sample(NULL, 0.0, &p), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_start(NULL, &p), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_end_pose(NULL, &p), OMNISYNTH_ERR_NULL);
    CHECK(omnisynth_trajectory_family(NULL) == NULL);
    CHECK_ERR(omnisynth_trajectory_structure(NULL, (char *)buf, sizeof buf), OMNISYNTH_ERR_NULL);
    omnisynth_trajectory_free(NULL);

    /* Too-small buffers, NULL outputs, a NaN time. */
    CHECK(omnisynth_solve(origin, pose(2.0, -1.0, 1.0), &t) == OMNISYNTH_OK);
    size_t n = omnisynth_trajectory_segment_count(t);
    CHECK(n >= 2);
    for (size_t i = 0; i < 4 * 32; i++) buf[i] = -7.0;
    CHECK_ERR(omnisynth_trajectory_segments(t, buf, n - 1), OMNISYNTH_ERR_BUFFER_TOO_SMALL);
    int untouched = 1;
    for (size_t i = 0; i < 4 * 32; i++) untouched &= buf[i] == -7.0;
    CHECK(untouched);
    CHECK_ERR(omnisynth_trajectory_segments(t, NULL, 0), OMNISYNTH_ERR_BUFFER_TOO_SMALL);
    CHECK_ERR(omnisynth_trajectory_segments(t, NULL, n), OMNISYNTH_ERR_NULL);
    char small[2] = {'x', 'x'};
    CHECK_ERR(omnisynth_trajectory_structure(t, small, sizeof small), OMNISYNTH_ERR_BUFFER_TOO_SMALL);
    CHECK(small[0] == 'x');
    CHECK_ERR(omnisynth_trajectory_structure(t, NULL, 64), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_sample(t, NAN, &p), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_trajectory_sample(t, 0.5, NULL), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_start(t, NULL), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_end_pose(t, NULL), OMNISYNTH_ERR_NULL);
    /* Times outside [0, T] clamp. */
    CHECK(omnisynth_trajectory_sample(t, -5.0, &p) == OMNISYNTH_OK);
    CHECK(close_pose(p, origin, 1e-12));
    CHECK(omnisynth_trajectory_sample(t, INFINITY, &p) == OMNISYNTH_OK);
    CHECK(close_pose(p, pose(2.0, -1.0, 1.0), 1e-6));
    omnisynth_trajectory_free(t);
}

static void test_tables(const char *table_path) {
    const omnisynth_table *emb = omnisynth_table_embedded();
    CHECK(emb != NULL);
    CHECK(emb == omnisynth_table_embedded());
    omnisynth_pose starts[4] = {pose(0.0, 0.0, 0.0), pose(1.0, 2.0, 0.3), pose(-1.0, 0.5, -2.0),
                                pose(4.0, 4.0, 1.0)};
    omnisynth_pose goals[4] = {pose(3.0, 1.0, 0.5), pose(-2.0, 4.0, -2.5), pose(5.0, -3.0, 1.5),
                               pose(-14.0, 9.0, 0.0) /* beyond the extent: exact */};
    double cost[4], bound[4], origin_cost[4];
    CHECK(omnisynth_table_cost(emb, starts, goals, 4, cost) == OMNISYNTH_OK);
    CHECK(omnisynth_table_lower_bound(emb, starts, goals, 4, bound) == OMNISYNTH_OK);
    CHECK(omnisynth_table_cost(emb, NULL, goals, 4, origin_cost) == OMNISYNTH_OK);
    CHECK(origin_cost[0] == cost[0]);
    for (int i = 0; i < 4; i++) {
        omnisynth_trajectory *t = NULL;
        CHECK(omnisynth_solve(starts[i], goals[i], &t) == OMNISYNTH_OK);
        double exact = omnisynth_trajectory_time(t);
        CHECK(bound[i] <= exact + 1e-9);
        CHECK(fabs(cost[i] - exact) <= 0.05 * exact);
        omnisynth_trajectory_free(t);
        CHECK(omnisynth_table_solve(emb, starts[i], goals[i], &t) == OMNISYNTH_OK);
        CHECK(omnisynth_trajectory_time(t) >= exact - 1e-9);
        CHECK(omnisynth_trajectory_time(t) <= exact + 1e-6);
        omnisynth_trajectory_free(t);
    }
    /* The file the embedded table was made from answers the same. */
    omnisynth_table *loaded = NULL;
    CHECK(omnisynth_table_load(table_path, &loaded) == OMNISYNTH_OK);
    CHECK(loaded != NULL);
    double again[4] = {0};
    CHECK(omnisynth_table_cost(loaded, starts, goals, 4, again) == OMNISYNTH_OK);
    CHECK(memcmp(again, cost, sizeof cost) == 0);
    omnisynth_table_free(loaded);
    /* Freeing the static table is a no-op. */
    omnisynth_table_free((omnisynth_table *)emb);
    CHECK(omnisynth_table_cost(emb, NULL, goals, 1, again) == OMNISYNTH_OK);
    CHECK(again[0] == origin_cost[0]);
    omnisynth_table_free(NULL);
}

static int write_file(const char *path, const unsigned char *bytes, size_t n) {
    FILE *f = fopen(path, "wb");
    if (f == NULL) return 0;
    size_t w = fwrite(bytes, 1, n, f);
    return fclose(f) == 0 && w == n;
}

static void test_table_errors(const char *table_path, const char *scratch) {
    omnisynth_table *t = (omnisynth_table *)&passed; /* must be reset to NULL */
    CHECK_ERR(omnisynth_table_load("/nonexistent/omnisynth/table.omt", &t), OMNISYNTH_ERR_IO);
    CHECK(t == NULL);
    CHECK(strstr(omnisynth_last_error(), "/nonexistent/omnisynth/table.omt") != NULL);
    CHECK_ERR(omnisynth_table_load(NULL, &t), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_table_load(table_path, NULL), OMNISYNTH_ERR_NULL);

    char path[4096];
    snprintf(path, sizeof path, "%s/corrupt.omt", scratch);
    const char *garbage = "this is not a table, only some text";
    CHECK(write_file(path, (const unsigned char *)garbage, strlen(garbage)));
    CHECK_ERR(omnisynth_table_load(path, &t), OMNISYNTH_ERR_INVALID_TABLE);
    CHECK(t == NULL);
    CHECK(strstr(omnisynth_last_error(), "corrupt.omt") != NULL);

    /* The real table with one byte flipped, then cut in half. */
    FILE *f = fopen(table_path, "rb");
    CHECK(f != NULL);
    if (f == NULL) return;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *bytes = malloc((size_t)len);
    CHECK(fread(bytes, 1, (size_t)len, f) == (size_t)len);
    fclose(f);
    bytes[len / 2] ^= 0x55;
    CHECK(write_file(path, bytes, (size_t)len));
    CHECK_ERR(omnisynth_table_load(path, &t), OMNISYNTH_ERR_INVALID_TABLE);
    bytes[len / 2] ^= 0x55;
    CHECK(write_file(path, bytes, (size_t)len / 2));
    CHECK_ERR(omnisynth_table_load(path, &t), OMNISYNTH_ERR_INVALID_TABLE);
    CHECK(t == NULL);
    free(bytes);
    remove(path);

    /* Batch queries: NULL arguments, a NaN pair among good ones. */
    const omnisynth_table *emb = omnisynth_table_embedded();
    omnisynth_pose goals[3] = {pose(1.0, 0.0, 0.0), pose(NAN, 0.0, 0.0), pose(0.0, 1.0, 0.0)};
    double out[3];
    CHECK_ERR(omnisynth_table_cost(emb, NULL, goals, 3, out), OMNISYNTH_ERR_NON_FINITE);
    CHECK(out[0] > 0.0 && isnan(out[1]) && out[2] > 0.0);
    CHECK(strncmp(omnisynth_last_error(), "pair 1:", 7) == 0);
    CHECK_ERR(omnisynth_table_lower_bound(emb, NULL, goals, 3, out), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_table_cost(NULL, NULL, goals, 3, out), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_table_cost(emb, NULL, NULL, 3, out), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_table_cost(emb, NULL, goals, 3, NULL), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_table_lower_bound(NULL, NULL, goals, 3, out), OMNISYNTH_ERR_NULL);
    CHECK(omnisynth_table_cost(emb, NULL, NULL, 0, NULL) == OMNISYNTH_OK);
    omnisynth_trajectory *tr = (omnisynth_trajectory *)&passed;
    CHECK_ERR(omnisynth_table_solve(NULL, goals[0], goals[0], &tr), OMNISYNTH_ERR_NULL);
    CHECK(tr == NULL);
    CHECK_ERR(omnisynth_table_solve(emb, goals[0], goals[1], &tr), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_table_solve(emb, goals[0], goals[0], NULL), OMNISYNTH_ERR_NULL);
}

/*
 * Every table entry point refuses what omnisynth_solve refuses, with the same
 * status and message (batches prefix "pair 0: "); beyond the 1e6 limit too,
 * where omnisynth_table_lower_bound used to answer. The identity is a spin.
 */
static void test_refused_alike(void) {
    const omnisynth_table *emb = omnisynth_table_embedded();
    omnisynth_pose o = pose(0.0, 0.0, 0.0);
    omnisynth_pose cases[][2] = {
        {o, {NAN, 0.0, 0.0}},        {o, {0.0, INFINITY, 0.0}},   {{0.0, NAN, 0.0}, {1.0, 0.0, 0.0}},
        {o, {2e6, 0.0, 0.0}},        {o, {8e5, -8e5, 0.3}},       {{1e6, 0.0, 0.0}, {-1e6, 0.0, 0.0}},
        {o, {1e300, 1e300, 0.0}},
    };
    char want[512];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        omnisynth_pose s = cases[i][0], g = cases[i][1];
        omnisynth_trajectory *t = NULL;
        int code = omnisynth_solve(s, g, &t);
        CHECK(code != OMNISYNTH_OK && t == NULL);
        snprintf(want, sizeof want, "pair 0: %s", omnisynth_last_error());
        CHECK(strlen(want) < 200);
        double v = 0.0;
        CHECK(omnisynth_table_cost(emb, &s, &g, 1, &v) == code);
        CHECK(strcmp(omnisynth_last_error(), want) == 0 && isnan(v));
        v = 0.0;
        CHECK(omnisynth_table_lower_bound(emb, &s, &g, 1, &v) == code);
        CHECK(strcmp(omnisynth_last_error(), want) == 0 && isnan(v));
        CHECK(omnisynth_table_solve(emb, s, g, &t) == code && t == NULL);
        CHECK(strcmp(omnisynth_last_error(), want + strlen("pair 0: ")) == 0);
    }
    omnisynth_trajectory *id = NULL;
    CHECK(omnisynth_solve(o, o, &id) == OMNISYNTH_OK);
    CHECK(strcmp(omnisynth_trajectory_family(id), "spin") == 0);
    CHECK(omnisynth_trajectory_segment_count(id) == 0);
    omnisynth_trajectory_free(id);
}

static void test_misc(void) {
    const char *v = omnisynth_version();
    CHECK(v != NULL && strlen(v) >= 5 && strchr(v, '.') != NULL);
    CHECK(strcmp(omnisynth_status_string(OMNISYNTH_OK), "OMNISYNTH_OK") == 0);
    CHECK(strcmp(omnisynth_status_string(OMNISYNTH_ERR_BUFFER_TOO_SMALL),
                 "OMNISYNTH_ERR_BUFFER_TOO_SMALL") == 0);
    CHECK(strcmp(omnisynth_status_string(-3), "unknown status") == 0);
}

/*
 * Velocity commands: a robot with base_link +x opposite wheel 1 and 3 cm
 * wheels; the commands, held for their durations and integrated here in
 * base_link (a rotation about the instantaneous centre), reach the goal; every
 * switch time is a sample time; the errors.
 */
static void test_commands(void) {
    omnisynth_robot robot = {0.15, 1.0, PI, 0.03};
    omnisynth_pose start_base = pose(0.1, -0.2, 0.3), goal_base = pose(0.5, 0.1, 2.0);
    omnisynth_pose ms, mg;
    CHECK(omnisynth_robot_model_pose(robot, start_base, &ms) == OMNISYNTH_OK);
    CHECK(omnisynth_robot_model_pose(robot, goal_base, &mg) == OMNISYNTH_OK);
    CHECK(fabs(ms.x - 0.1 / 0.15) < 1e-15 && fabs(ms.theta - (0.3 - PI)) < 1e-15);
    omnisynth_trajectory *t = NULL;
    CHECK(omnisynth_solve(ms, mg, &t) == OMNISYNTH_OK);
    size_t count = 0;
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, 0.02, NULL, 0, &count),
              OMNISYNTH_ERR_BUFFER_TOO_SMALL);
    CHECK(count > 2);
    omnisynth_command *c = calloc(count, sizeof *c);
    CHECK(c != NULL);
    if (c == NULL) return;
    size_t again = 0;
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, 0.02, c, count - 1, &again),
              OMNISYNTH_ERR_BUFFER_TOO_SMALL);
    CHECK(again == count && c[0].duration == 0.0 && c[0].t == 0.0);
    CHECK(omnisynth_trajectory_commands(t, robot, 0.02, c, count, &again) == OMNISYNTH_OK);
    CHECK(again == count);
    double x = start_base.x, y = start_base.y, yaw = start_base.theta;
    for (size_t k = 0; k < count; k++) {
        double h = c[k].duration, w = c[k].omega;
        double vx = cos(yaw) * c[k].vx - sin(yaw) * c[k].vy;
        double vy = sin(yaw) * c[k].vx + cos(yaw) * c[k].vy;
        if (fabs(w) < 1e-12) {
            x += vx * h;
            y += vy * h;
        } else {
            double cx = x - vy / w, cy = y + vx / w, dx = x - cx, dy = y - cy;
            x = cx + cos(w * h) * dx - sin(w * h) * dy;
            y = cy + sin(w * h) * dx + cos(w * h) * dy;
            yaw += w * h;
        }
        for (int i = 0; i < 3; i++) {
            CHECK(fabs(c[k].wheel_speed[i]) <= 1.0 + 1e-12);
            CHECK(fabs(c[k].wheel_rate[i] * 0.03 - c[k].wheel_speed[i]) < 1e-12);
        }
        if (k + 1 < count) CHECK(fabs(c[k].t + c[k].duration - c[k + 1].t) < 1e-15);
    }
    CHECK(hypot(x - goal_base.x, y - goal_base.y) < 1e-9);
    CHECK(fabs(angle_diff(yaw, goal_base.theta)) < 1e-9);
    CHECK(c[count - 1].segment == omnisynth_trajectory_segment_count(t));
    CHECK(c[count - 1].vx == 0.0 && c[count - 1].omega == 0.0);
    /* Every switch (in seconds: model time times L/V) is a sample time. */
    size_t n = omnisynth_trajectory_segment_count(t);
    double *seg = calloc(4 * n, sizeof *seg);
    CHECK(seg != NULL && omnisynth_trajectory_segments(t, seg, n) == OMNISYNTH_OK);
    double sw = 0.0;
    for (size_t j = 0; seg != NULL && j + 1 < n; j++) {
        sw += seg[4 * j + 3] * 0.15;
        int found = 0;
        for (size_t k = 0; k < count; k++) {
            if (fabs(c[k].t - sw) < 1e-12 && c[k].segment == j + 1) found = 1;
        }
        CHECK(found);
    }
    free(seg);
    /* No wheel radius: NaN rates. */
    omnisynth_robot plain = {0.15, 1.0, 0.0, 0.0};
    CHECK(omnisynth_trajectory_commands(t, plain, 0.02, c, count, &again) == OMNISYNTH_OK);
    CHECK(isnan(c[0].wheel_rate[0]) && !isnan(c[0].wheel_speed[0]));
    /* Errors. */
    omnisynth_robot bad = {0.0, 1.0, 0.0, 0.0};
    CHECK_ERR(omnisynth_trajectory_commands(t, bad, 0.02, c, count, &again),
              OMNISYNTH_ERR_INVALID_ARGUMENT);
    bad = robot;
    bad.wheel_radius = -1.0;
    CHECK_ERR(omnisynth_trajectory_commands(t, bad, 0.02, c, count, &again),
              OMNISYNTH_ERR_INVALID_ARGUMENT);
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, 0.0, c, count, &again),
              OMNISYNTH_ERR_INVALID_ARGUMENT);
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, NAN, c, count, &again),
              OMNISYNTH_ERR_INVALID_ARGUMENT);
    CHECK_ERR(omnisynth_trajectory_commands(NULL, robot, 0.02, c, count, &again),
              OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, 0.02, c, count, NULL), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_trajectory_commands(t, robot, 0.02, NULL, 5, &again), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_robot_model_pose(robot, pose(NAN, 0, 0), &ms), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_robot_model_pose(robot, start_base, NULL), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_robot_model_pose(bad, start_base, &ms), OMNISYNTH_ERR_INVALID_ARGUMENT);
    free(c);
    omnisynth_trajectory_free(t);
}

/* End pose of twist rows (ux, uy, omega, duration) from the origin,
 * integrated here: the world velocity turns at omega along a segment. */
static omnisynth_pose integrate_twists(const double *tw, size_t n) {
    double x = 0.0, y = 0.0, th = 0.0;
    for (size_t k = 0; k < n; k++) {
        const double *r = tw + 4 * k;
        double vx = cos(th) * r[0] - sin(th) * r[1], vy = sin(th) * r[0] + cos(th) * r[1];
        double a = r[2] * r[3], f, g;
        if (fabs(a) < 1e-6) {
            f = 1.0 - a * a / 6.0;
            g = a / 2.0;
        } else {
            f = sin(a) / a;
            g = 2.0 * sin(a / 2.0) * sin(a / 2.0) / a;
        }
        x += r[3] * (f * vx - g * vy);
        y += r[3] * (f * vy + g * vx);
        th += a;
    }
    return pose(x, y, th);
}

/* Wheel layouts: every constructor, solves that reach the goal (integrated
 * here from the twists), are certified, report every wheel within its bound
 * and match the layouts' reference times; the kiwi layout equals
 * omnisynth_solve; bad layouts and NULLs are refused with a message. */
static void test_layouts(void) {
    omnisynth_layout *l[5] = {NULL, NULL, NULL, NULL, NULL};
    const double omni_deg[4] = {60.0, 135.0, 225.0, 300.0};
    const double mec_rows[12] = {1, -1, -0.9, 1, 1, 0.9, 1, 1, -0.9, 1, -1, 0.9};
    CHECK(omnisynth_layout_kiwi(&l[0]) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_xdrive(&l[1]) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_mecanum(0.5, 0.4, &l[2]) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_omni(omni_deg, 4, &l[3]) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_rows(mec_rows, 4, &l[4]) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_wheels(l[0]) == 3 && omnisynth_layout_wheels(l[3]) == 4);
    /* Reference goal r0 of tests/data/layouts (xdrive, mecanum, omni csv) and its times. */
    const struct { int layout; omnisynth_pose goal; double t_ref; } refs[] = {
        {1, {0.4479831238983518, -5.434938816792369, 3.0601751064104974}, 6.91629030318394},
        {2, {0.4479831238983518, -5.434938816792369, 3.0601751064104974}, 8.207528005119444},
        {3, {0.4479831238983518, -5.434938816792369, 3.0601751064104974}, 6.524400728973837},
        {4, {0.4479831238983518, -5.434938816792369, 3.0601751064104974}, 8.207528005119444},
    };
    omnisynth_pose origin = pose(0.0, 0.0, 0.0);
    double times[5] = {0};
    for (size_t i = 0; i < sizeof refs / sizeof refs[0]; i++) {
        omnisynth_trajectory *t = NULL;
        CHECK(omnisynth_solve_with(l[refs[i].layout], origin, refs[i].goal, &t) == OMNISYNTH_OK);
        if (t == NULL) continue;
        double time = omnisynth_trajectory_time(t);
        times[refs[i].layout] = time;
        if (refs[i].t_ref > 0.0) CHECK(time <= refs[i].t_ref * (1.0 + 1e-6));
        size_t n = omnisynth_trajectory_segment_count(t);
        double tw[4 * 16], ws[4 * 16];
        CHECK(n >= 1 && n <= 16);
        CHECK(omnisynth_trajectory_twists(t, tw, 16) == OMNISYNTH_OK);
        CHECK(close_pose(integrate_twists(tw, n), refs[i].goal, 1e-7));
        CHECK(omnisynth_layout_wheel_speeds(l[refs[i].layout], t, ws, 16) == OMNISYNTH_OK);
        for (size_t k = 0; k < 4 * n; k++) CHECK(fabs(ws[k]) <= 1.0 + 1e-12);
        CHECK(omnisynth_layout_certificate_gap(l[refs[i].layout], t) < 1e-6);
        CHECK_ERR(omnisynth_layout_wheel_speeds(l[refs[i].layout], t, ws, 0),
                  OMNISYNTH_ERR_BUFFER_TOO_SMALL);
        omnisynth_trajectory_free(t);
    }
    /* Mecanum from its rows is the same layout. */
    CHECK(times[2] > 0.0 && times[4] == times[2]);
    /* The kiwi layout is omnisynth_solve, bit for bit. */
    omnisynth_trajectory *a = NULL, *b = NULL;
    CHECK(omnisynth_solve(origin, pose(1.0, 2.0, 3.0), &a) == OMNISYNTH_OK);
    CHECK(omnisynth_solve_with(l[0], origin, pose(1.0, 2.0, 3.0), &b) == OMNISYNTH_OK);
    CHECK(a && b && omnisynth_trajectory_time(a) == omnisynth_trajectory_time(b));
    omnisynth_trajectory_free(a);
    omnisynth_trajectory_free(b);
    /* Errors. */
    omnisynth_layout *bad = (omnisynth_layout *)&bad;
    CHECK_ERR(omnisynth_layout_mecanum(-1.0, 0.0, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    CHECK(bad == NULL);
    CHECK_ERR(omnisynth_layout_mecanum(NAN, 0.4, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    CHECK_ERR(omnisynth_layout_omni(omni_deg, 2, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    const double rank2[9] = {1, 0, 0, 2, 0, 0, 0, 1, 0};
    CHECK_ERR(omnisynth_layout_rows(rank2, 3, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    double many[17];
    for (int k = 0; k < 17; k++) many[k] = 20.0 * k;
    CHECK_ERR(omnisynth_layout_omni(many, 17, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    CHECK_ERR(omnisynth_layout_omni(NULL, 4, &bad), OMNISYNTH_ERR_NULL);
    CHECK_ERR(omnisynth_layout_omni(NULL, 0, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    CHECK_ERR(omnisynth_layout_xdrive(NULL), OMNISYNTH_ERR_NULL);
    CHECK(bad == NULL);
    omnisynth_trajectory *t = (omnisynth_trajectory *)&t;
    CHECK_ERR(omnisynth_solve_with(NULL, origin, origin, &t), OMNISYNTH_ERR_NULL);
    CHECK(t == NULL);
    CHECK_ERR(omnisynth_solve_with(l[1], origin, pose(NAN, 0.0, 0.0), &t), OMNISYNTH_ERR_NON_FINITE);
    CHECK_ERR(omnisynth_solve_with(l[1], origin, pose(2e6, 0.0, 0.0), &t), OMNISYNTH_ERR_TOO_FAR);
    CHECK(isnan(omnisynth_layout_certificate_gap(NULL, NULL)));
    CHECK(omnisynth_layout_wheels(NULL) == 0);
    CHECK(strcmp(omnisynth_status_string(OMNISYNTH_ERR_INVALID_LAYOUT), "OMNISYNTH_ERR_INVALID_LAYOUT") == 0);
    omnisynth_layout_free(NULL);
    /* A base given by its wheels in metres: mecanum at (±0.2, ±0.16) m on a
     * robot with L = 0.4 m is mecanum (0.5, 0.4), whose times it gives. */
    omnisynth_robot robot = {0.4, 1.5, 0.0, 0.0};
    const double q = 0.7853981633974483; /* π/4 */
    const omnisynth_wheel mec_wheels[4] = {
        {0.2, 0.16, 0.0, -q}, {0.2, -0.16, 0.0, q}, {-0.2, 0.16, 0.0, q}, {-0.2, -0.16, 0.0, -q}};
    omnisynth_layout *phys = NULL;
    CHECK(omnisynth_robot_layout(robot, mec_wheels, 4, &phys) == OMNISYNTH_OK);
    CHECK(omnisynth_layout_wheels(phys) == 4);
    omnisynth_trajectory *tp = NULL;
    CHECK(omnisynth_solve_with(phys, origin, refs[1].goal, &tp) == OMNISYNTH_OK);
    CHECK(tp && fabs(omnisynth_trajectory_time(tp) - times[2]) <= 1e-9 * times[2]);
    omnisynth_trajectory_free(tp);
    omnisynth_layout_free(phys);
    omnisynth_wheel broken[4];
    memcpy(broken, mec_wheels, sizeof broken);
    broken[2].roller = 2.0 * q; /* rollers parallel to the rim */
    CHECK_ERR(omnisynth_robot_layout(robot, broken, 4, &bad), OMNISYNTH_ERR_INVALID_ARGUMENT);
    CHECK(strstr(omnisynth_last_error(), "wheel 3") != NULL);
    CHECK_ERR(omnisynth_robot_layout(robot, mec_wheels, 2, &bad), OMNISYNTH_ERR_INVALID_LAYOUT);
    CHECK_ERR(omnisynth_robot_layout(robot, NULL, 4, &bad), OMNISYNTH_ERR_NULL);
    omnisynth_robot no_size = {0.0, 1.5, 0.0, 0.0};
    CHECK_ERR(omnisynth_robot_layout(no_size, mec_wheels, 4, &bad), OMNISYNTH_ERR_INVALID_ARGUMENT);
    CHECK(bad == NULL);
    for (int k = 0; k < 5; k++) omnisynth_layout_free(l[k]);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s TABLE.omt SCRATCH_DIR\n", argv[0]);
        return 2;
    }
    CHECK(strlen(omnisynth_last_error()) == 0);
    test_misc();
    test_solve();
    test_nearly_pure_rotations();
    test_solve_errors();
    test_commands();
    test_tables(argv[1]);
    test_table_errors(argv[1], argv[2]);
    test_refused_alike();
    test_layouts();
    printf("omnisynth C ABI %s: %d passed, %d failed\n", omnisynth_version(), passed, failed);
    return failed == 0 ? 0 : 1;
}
