/* test_model_yaml.c: the robot model reader: shipped models, DOF order,
 * sugar expansion (tri-axial, torsional, segments), the rigid copy, the
 * geometry (modified DH, rpy) and every bad-input class with its place. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "generator/model_int.h"
#include "generator/topo.h"

//---- helpers ----

static void load_ok(const char *rel, fm_topo *t)
{
    fm_error err = {0};
    if (fm_topo_read_yaml(fm_test_src(rel), t, &err)) {
        print_error("%s: %s\n", rel, err.msg);
        fail();
    }
}

static int body_index(const fm_topo *t, const char *name)
{
    for (int i = 0; i < t->nbody; i++)
        if (strcmp(t->body[i].name, name) == 0)
            return i;
    print_error("no body '%s'\n", name);
    fail();
    return -1;
}

static int param_index(const fm_topo *t, const char *name)
{
    for (int i = 0; i < t->nparam; i++)
        if (strcmp(t->param[i].name, name) == 0)
            return i;
    return -1;
}

// 4x4 homogeneous transforms, row-major
static void tf_mul(const double A[16], const double B[16], double C[16])
{
    double T[16];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            T[4 * i + j] = 0;
            for (int k = 0; k < 4; k++)
                T[4 * i + j] += A[4 * i + k] * B[4 * k + j];
        }
    memcpy(C, T, sizeof T);
}

static void tf_from(const double xyz[3], const double R[9], double T[16])
{
    memset(T, 0, 16 * sizeof *T);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            T[4 * i + j] = R[3 * i + j];
        T[4 * i + 3] = xyz[i];
    }
    T[15] = 1;
}

// rotation by angle q about unit axis e (Rodrigues)
static void rot_axis(const double e[3], double q, double R[9])
{
    double c = cos(q), s = sin(q), v = 1 - c;
    double x = e[0], y = e[1], z = e[2];
    double M[9] = {c + x * x * v,     x * y * v - z * s, x * z * v + y * s,
                   y * x * v + z * s, c + y * y * v,     y * z * v - x * s,
                   z * x * v - y * s, z * y * v + x * s, c + z * z * v};
    memcpy(R, M, sizeof M);
}

// forward kinematics of the topology: world pose of every body, and of
// the TCP, at the DOF values q (ndof)
static void fk(const fm_topo *t, const double *q, double (*T)[16],
               double tcp[16])
{
    static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const double z3[3] = {0, 0, 0};
    for (int i = 0; i < t->nbody; i++) {
        const fm_body *b = &t->body[i];
        double R[9], A[16], J[16];
        fm_rpy_to_rot(b->origin_rpy, R);
        tf_from(b->origin_xyz, R, A);
        int k = fm_topo_dof_of_body(t, i);
        if (b->joint == FM_JOINT_REVOLUTE) {
            rot_axis(b->axis, q[k], R);
            tf_from(z3, R, J);
        } else {
            double d[3] = {0, 0, 0};
            for (int a = 0; a < 3 && b->joint == FM_JOINT_PRISMATIC; a++)
                d[a] = b->axis[a] * q[k];
            tf_from(d, I3, J);
        }
        tf_mul(A, J, A);
        if (b->parent >= 0)
            tf_mul(T[b->parent], A, T[i]);
        else
            memcpy(T[i], A, sizeof A);
    }
    double R[9], A[16];
    fm_rpy_to_rot(t->tcp_rpy, R);
    tf_from(t->tcp_xyz, R, A);
    tf_mul(T[t->tcp_body], A, tcp);
}

// the DOF vector of a named pose: actuated DOFs from the pose, others 0
static double *pose_q(const fm_topo *t, const char *name)
{
    int n = fm_topo_ndof(t), k = 0;
    double *q = calloc(n, sizeof *q);
    const fm_pose *p = NULL;
    for (int i = 0; i < t->npose; i++)
        if (strcmp(t->pose[i].name, name) == 0)
            p = &t->pose[i];
    assert_non_null(p);
    for (int i = 0; i < t->nbody; i++) {
        int d = fm_topo_dof_of_body(t, i);
        if (d >= 0 && t->body[i].actuated)
            q[d] = p->q[k++];
    }
    return q;
}

//---- shipped models ----

static void test_tx200_counts(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("models/tx200.yaml", &t);
    assert_string_equal(t.name, "tx200");
    int ndof = fm_topo_ndof(&t), nact = 0, njoint = 0, nlink = 0;
    for (int i = 0; i < t.nbody; i++) {
        const fm_body *b = &t.body[i];
        if (b->joint == FM_JOINT_FIXED)
            continue;
        nact += b->actuated;
        njoint += !b->actuated && b->flex == FM_FLEX_JOINT;
        nlink += !b->actuated && b->flex == FM_FLEX_LINK;
        if (!b->actuated) { // every spring has its parameters
            assert_true(b->k_param >= 0 && b->d_param >= 0);
            assert_int_equal(t.param[b->k_param].kind, FM_PARAM_STIFFNESS);
            assert_int_equal(t.param[b->d_param].kind, FM_PARAM_DAMPING);
            assert_close(t.param[b->d_param].value,
                         1e-3 * t.param[b->k_param].value, 1e-15, 0);
            assert_true(b->armature == 0);
        }
    }
    assert_int_equal(ndof, 40);
    assert_int_equal(nact, 6);
    assert_int_equal(njoint, 18);
    assert_int_equal(nlink, 16);
    assert_int_equal(t.nparam, 1 + 2 * 34);

    // named parameters with the file's values
    static const struct { const char *name; double v; int kind; } p[] = {
        {"k_link1_z", 3e6, FM_PARAM_STIFFNESS},
        {"k_link1_x", 9e6, FM_PARAM_STIFFNESS},
        {"d_link2_y", 1.2e4, FM_PARAM_DAMPING},
        {"k_link6_z", 1.5e5, FM_PARAM_STIFFNESS},
        {"k_link2_b1y", 1e7, FM_PARAM_STIFFNESS},
        {"d_link3_b4x", 1e4, FM_PARAM_DAMPING},
        {"spindle_mass", 30, FM_PARAM_MASS},
    };
    for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) {
        int k = param_index(&t, p[i].name);
        assert_true(k >= 0);
        assert_close(t.param[k].value, p[i].v, 1e-15, 0);
        assert_int_equal(t.param[k].kind, p[i].kind);
    }
    // rotor inertias on the actuated joints, in order
    static const double arm[6] = {40, 40, 20, 4, 4, 2};
    for (int j = 0, k = 0; j < t.nbody; j++)
        if (t.body[j].joint != FM_JOINT_FIXED && t.body[j].actuated)
            assert_close(t.body[j].armature, arm[k++], 1e-15, 0);
    // the spindle's mass is a parameter
    const fm_body *sp = &t.body[body_index(&t, "spindle")];
    assert_int_equal(sp->mass_param, param_index(&t, "spindle_mass"));
    // tri-axial order after joint 2: z, then x, then y of the joint frame
    int j2 = body_index(&t, "link2");
    assert_string_equal(t.body[j2 + 1].name, "link2_z");
    assert_true(t.body[j2 + 1].axis[2] == 1);
    assert_string_equal(t.body[j2 + 2].name, "link2_x");
    assert_true(t.body[j2 + 2].axis[0] == 1);
    assert_string_equal(t.body[j2 + 3].name, "link2_y");
    assert_true(t.body[j2 + 3].axis[1] == 1);
    assert_true(t.body[j2].mass == 0 && t.body[j2 + 1].mass == 0 &&
                t.body[j2 + 2].mass == 0 && t.body[j2 + 3].mass > 0);
    fm_topo_free(&t);
}

static void test_tx200_poses(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("models/tx200.yaml", &t);
    double (*T)[16] = malloc(t.nbody * sizeof *T), tcp[16];
    // docs/models.md: milling TCP at (1.14, 0, 0.52), tool pointing down
    double *q = pose_q(&t, "milling");
    fk(&t, q, T, tcp);
    assert_close(tcp[3], 1.14, 1e-12, 1);
    assert_close(tcp[7], 0.0, 1e-12, 1);
    assert_close(tcp[11], 0.52, 1e-12, 1);
    assert_close(tcp[10], -1.0, 1e-12, 1); // TCP z along world -z
    free(q);
    q = pose_q(&t, "home");
    fk(&t, q, T, tcp);
    assert_close(tcp[3], 1.05, 1e-12, 1);
    assert_close(tcp[11], 1.148, 1e-12, 1);
    assert_close(tcp[10], -1.0, 1e-12, 1);
    // all joints at zero: the arm stands straight up
    memset(q, 0, fm_topo_ndof(&t) * sizeof *q);
    fk(&t, q, T, tcp);
    assert_close(tcp[3], 0.25, 1e-12, 1);
    assert_close(tcp[11], 0.642 + 0.95 + 0.8 + 0.194 + 0.25, 1e-12, 1);
    free(q);
    free(T);
    fm_topo_free(&t);
}

// joint 4's springs pivot at the elbow, -d_4 along z4: link4_z sits there,
// link4_back returns to the wrist and carries the mass and link5; no other
// joint has a pivot, so none has a _back frame
static void test_tx200_pivot(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("models/tx200.yaml", &t);
    assert_int_equal(t.nbody, 42);
    int j4 = body_index(&t, "link4");
    static const char *const names[] = {"link4_z", "link4_x", "link4_y",
                                        "link4_back"};
    for (int i = 0; i < 4; i++) {
        const fm_body *b = &t.body[j4 + 1 + i];
        assert_string_equal(b->name, names[i]);
        assert_int_equal(b->parent, j4 + i);
        assert_true(b->origin_rpy[0] == 0 && b->origin_rpy[1] == 0 &&
                    b->origin_rpy[2] == 0);
        double z = i == 0 ? -0.8 : i == 3 ? 0.8 : 0;
        assert_true(b->origin_xyz[0] == 0 && b->origin_xyz[1] == 0 &&
                    b->origin_xyz[2] == z);
        assert_true(i == 3 ? b->mass == 80 : b->mass == 0);
    }
    const fm_body *back = &t.body[j4 + 4];
    assert_int_equal(back->joint, FM_JOINT_FIXED);
    assert_int_equal(fm_topo_dof_of_body(&t, j4 + 4), -1);
    assert_true(back->com[2] == -0.15); // as written: the body frame
    assert_int_equal(t.body[body_index(&t, "link5")].parent, j4 + 4);
    int nback = 0;
    for (int i = 0; i < t.nbody; i++) {
        size_t n = strlen(t.body[i].name);
        nback += n > 5 && strcmp(t.body[i].name + n - 5, "_back") == 0;
    }
    assert_int_equal(nback, 1);
    fm_topo_free(&t);
}

// the modified-DH origin reproduces RotX(alpha) TransX(a) RotZ(theta)
// TransZ(d) for random and for gimbal-locked parameters
static void test_mdh_and_rpy(void **state)
{
    (void)state;
    uint64_t s = 12345;
    for (int it = 0; it < 200; it++) {
        double al = fm_test_rand(&s, -M_PI, M_PI);
        double th = fm_test_rand(&s, -M_PI, M_PI);
        if (it < 16) { // multiples of pi/2, where rpy is degenerate
            al = (it % 4 - 1) * M_PI_2;
            th = (it / 4 - 1) * M_PI_2;
        }
        double a = fm_test_rand(&s, -1, 1), d = fm_test_rand(&s, -1, 1);
        double xyz[3], rpy[3], R[9];
        fm_mdh_origin(al, a, d, th, xyz, rpy);
        fm_rpy_to_rot(rpy, R);
        double ca = cos(al), sa = sin(al), ct = cos(th), st = sin(th);
        double E[9] = {ct, -st, 0, ca * st, ca * ct, -sa, sa * st, sa * ct,
                       ca};
        for (int i = 0; i < 9; i++)
            assert_close(R[i], E[i], 1e-12, 1);
        assert_close(xyz[0], a, 1e-15, 1);
        assert_close(xyz[1], -sa * d, 1e-15, 1);
        assert_close(xyz[2], ca * d, 1e-15, 1);
    }
    // exact zeros and exact quarter turns for the generator to prune
    double xyz[3], rpy[3];
    fm_mdh_origin(-M_PI / 2, 0.25, 0, 0, xyz, rpy);
    assert_true(rpy[0] == -M_PI_2 && rpy[1] == 0 && rpy[2] == 0);
    assert_true(xyz[1] == 0 && xyz[2] == 0);
}

static void test_planar_and_toolmass(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("models/planar2r_flex.yaml", &t);
    assert_int_equal(fm_topo_ndof(&t), 4);
    static const char *const names[] = {"s1", "s1_t", "s2", "s2_t", "s3"};
    for (int i = 0; i < 5; i++)
        assert_string_equal(t.body[i].name, names[i]);
    assert_close(t.param[param_index(&t, "k_s1_t")].value, 1e6, 1e-15, 0);
    assert_close(t.param[param_index(&t, "d_s2_t")].value, 500, 1e-15, 0);
    assert_close(t.body[0].armature, 5, 1e-15, 0);
    assert_close(t.body[2].armature, 2, 1e-15, 0);
    double (*T)[16] = malloc(t.nbody * sizeof *T), tcp[16];
    double *q = pose_q(&t, "milling");
    fk(&t, q, T, tcp);
    assert_close(tcp[3], 1.2, 1e-12, 1);
    assert_close(tcp[7], 0, 1e-12, 1);
    assert_close(tcp[10], -1, 1e-12, 1);
    free(q);
    free(T);
    fm_topo_free(&t);

    load_ok("models/toolmass.yaml", &t);
    assert_int_equal(fm_topo_ndof(&t), 4);
    assert_int_equal(t.nparam, 4);
    assert_close(t.param[param_index(&t, "k_tool_x")].value, 1e5, 1e-15, 0);
    assert_close(t.param[param_index(&t, "d_tool_y")].value, 4e3, 1e-15, 0);
    const fm_body *tool = &t.body[body_index(&t, "tool_y")];
    assert_close(tool->mass, 200, 1e-15, 0);
    assert_int_equal(tool->flex, FM_FLEX_JOINT);
    assert_int_equal(tool->joint, FM_JOINT_PRISMATIC);
    fm_topo_free(&t);
}

//---- structure ----

static void test_dfs_order(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("tests/data/models/tree.yaml", &t);
    static const char *const order[] = {"d", "a", "b", "c2", "f", "c1", "e"};
    static const int parent[] = {-1, -1, 1, 2, 3, 2, 1};
    static const int dof[] = {0, 1, 2, 3, -1, 4, 5};
    assert_int_equal(t.nbody, 7);
    assert_int_equal(fm_topo_ndof(&t), 6);
    for (int i = 0; i < 7; i++) {
        assert_string_equal(t.body[i].name, order[i]);
        assert_int_equal(t.body[i].parent, parent[i]);
        assert_int_equal(fm_topo_dof_of_body(&t, i), dof[i]);
    }
    assert_int_equal(fm_topo_dof_of_body(&t, 7), -1);
    assert_true(t.body[2].axis[2] == 1); // normalised
    assert_int_equal(t.tcp_body, 4);
    // parameters: the list first, then springs in DOF order
    assert_string_equal(t.param[0].name, "payload");
    assert_int_equal(t.param[0].kind, FM_PARAM_MASS);
    assert_string_equal(t.param[1].name, "unused");
    assert_int_equal(t.param[1].kind, FM_PARAM_OTHER);
    assert_string_equal(t.param[2].name, "k_c1");
    assert_string_equal(t.param[3].name, "d_c1");
    assert_int_equal(t.body[4].mass_param, 0);
    assert_true(t.gravity[2] == -9.81); // the default
    assert_int_equal(t.npose, 2);
    assert_true(t.pose[1].q[4] == 0.5);
    // where each body was defined
    assert_int_equal(t.body[0].line, 13);
    assert_int_equal(t.body[0].col, 5);
    fm_topo_free(&t);
}

static void test_rigid_copy(void **state)
{
    (void)state;
    fm_topo t, r;
    fm_error err = {0};
    load_ok("models/tx200.yaml", &t);
    assert_int_equal(fm_topo_rigid(&t, &r, &err), 0);
    assert_int_equal(fm_topo_ndof(&r), 6);
    assert_int_equal(r.nbody, t.nbody);
    assert_int_equal(r.nparam, t.nparam);
    assert_int_equal(r.npose, t.npose);
    assert_int_equal(r.tcp_body, t.tcp_body);
    for (int i = 0; i < t.nbody; i++) {
        assert_string_equal(r.body[i].name, t.body[i].name);
        assert_true(r.body[i].mass == t.body[i].mass);
        if (t.body[i].joint != FM_JOINT_FIXED && !t.body[i].actuated)
            assert_int_equal(r.body[i].joint, FM_JOINT_FIXED);
        else
            assert_int_equal(r.body[i].joint, t.body[i].joint);
    }
    for (int i = 0; i < t.nparam; i++)
        assert_string_equal(r.param[i].name, t.param[i].name);
    // same TCP at every pose: the rigid model is the flexible one at rest
    double (*T)[16] = malloc(t.nbody * sizeof *T), a[16], b[16];
    double *qf = pose_q(&t, "milling"), *qr = pose_q(&r, "milling");
    fk(&t, qf, T, a);
    fk(&r, qr, T, b);
    for (int i = 0; i < 16; i++)
        assert_close(a[i], b[i], 1e-14, 1);
    free(qf);
    free(qr);
    free(T);
    fm_topo_free(&r);
    fm_topo_free(&t);
    assert_null(t.body); // freed and zeroed; freeing again is harmless
    fm_topo_free(&t);
}

// total mass, CoM and inertia (about the CoM, in frame of body `first`) of
// bodies first..last, which must be parallel frames offset by origin_xyz
static void composite(const fm_topo *t, int first, int last, double *m,
                      double c[3], double I[6])
{
    double pos[3] = {0, 0, 0}, mc[3] = {0, 0, 0}, M = 0;
    double (*at)[3] = calloc(last - first + 1, sizeof *at);
    for (int i = first; i <= last; i++) {
        const fm_body *b = &t->body[i];
        assert_true(b->origin_rpy[0] == 0 && b->origin_rpy[1] == 0 &&
                    b->origin_rpy[2] == 0);
        for (int a = 0; a < 3 && i > first; a++)
            pos[a] += b->origin_xyz[a];
        for (int a = 0; a < 3; a++) {
            at[i - first][a] = pos[a] + b->com[a];
            mc[a] += b->mass * at[i - first][a];
        }
        M += b->mass;
    }
    for (int a = 0; a < 3; a++)
        c[a] = mc[a] / M;
    memset(I, 0, 6 * sizeof *I);
    for (int i = first; i <= last; i++) {
        const fm_body *b = &t->body[i];
        double r[3] = {at[i - first][0] - c[0], at[i - first][1] - c[1],
                       at[i - first][2] - c[2]};
        double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        I[0] += b->inertia[0] + b->mass * (r2 - r[0] * r[0]);
        I[1] += b->inertia[1] + b->mass * (r2 - r[1] * r[1]);
        I[2] += b->inertia[2] + b->mass * (r2 - r[2] * r[2]);
        I[3] += b->inertia[3] - b->mass * r[0] * r[1];
        I[4] += b->inertia[4] - b->mass * r[0] * r[2];
        I[5] += b->inertia[5] - b->mass * r[1] * r[2];
    }
    *m = M;
    free(at);
}

static void test_segments_preserve_link(void **state)
{
    (void)state;
    fm_topo t;
    load_ok("models/tx200.yaml", &t);
    double m, c[3], I[6];
    // upper arm: 220 kg cylinder r 0.15, L 0.95 along x, CoM at 0.475
    composite(&t, body_index(&t, "link2_y"), body_index(&t, "link2_b4z"), &m,
              c, I);
    double ax = 220 * 0.15 * 0.15 / 2, tr = 220 * (3 * 0.15 * 0.15 +
                                                   0.95 * 0.95) / 12;
    assert_close(m, 220, 1e-14, 0);
    assert_close(c[0], 0.475, 1e-14, 0);
    assert_close(c[1], 0, 1e-15, 1);
    assert_close(c[2], 0, 1e-15, 1);
    assert_close(I[0], ax, 1e-13, 0);
    assert_close(I[1], tr, 1e-13, 0);
    assert_close(I[2], tr, 1e-13, 0);
    for (int i = 3; i < 6; i++)
        assert_close(I[i], 0, 1e-13, 1);
    // children hang where the unsegmented link would put them: joint 3 at
    // 0.95 along x2
    int j3 = body_index(&t, "link3");
    double (*T)[16] = malloc(t.nbody * sizeof *T), tcp[16];
    double *q = calloc(fm_topo_ndof(&t), sizeof *q);
    fk(&t, q, T, tcp);
    int j2 = body_index(&t, "link2");
    double d[3] = {T[j3][3] - T[j2][3], T[j3][7] - T[j2][7],
                   T[j3][11] - T[j2][11]};
    assert_close(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 0.95, 1e-14,
                 0);
    free(q);
    free(T);
    fm_topo_free(&t);
}

// a general link: off-axis CoM, products of inertia, segments along y
static void test_segments_general(void **state)
{
    (void)state;
    const char *dir = fm_test_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/seg.yaml", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("name: seg\n"
          "bodies:\n"
          "  - name: arm\n"
          "    parent: base\n"
          "    joint: {type: revolute, axis: [1, 0, 0]}\n"
          "    flex: {torsional: {k: 1e5, d: 10}}\n"
          "    mass: 12\n"
          "    com: [0.02, 0.31, -0.05]\n"
          "    inertia: {xx: 0.9, yy: 0.2, zz: 0.85, xy: 0.03, xz: -0.01,\n"
          "              yz: 0.02}\n"
          "    segments: {n: 3, axis: y, length: 0.6, k: 2e6, d: 20}\n"
          "  - name: hand\n"
          "    parent: arm\n"
          "    joint: {type: revolute, axis: [0, 1, 0],\n"
          "            origin: {xyz: [0, 0.6, 0.01]}}\n"
          "    mass: 1\n"
          "tcp: {body: arm, xyz: [0, 0.65, 0]}\n", f);
    fclose(f);
    fm_topo t;
    fm_error err = {0};
    assert_int_equal(fm_topo_read_yaml(path, &t, &err), 0);
    // arm, arm_t, arm_b1z, arm_b1x, arm_b2z, arm_b2x, hand
    assert_int_equal(t.nbody, 7);
    assert_int_equal(fm_topo_ndof(&t), 7);
    assert_string_equal(t.body[2].name, "arm_b1z");
    assert_int_equal(t.body[2].flex, FM_FLEX_LINK);
    assert_string_equal(t.body[3].name, "arm_b1x");
    assert_int_equal(t.body[6].parent, 5);
    double m, c[3], I[6];
    composite(&t, 1, 5, &m, c, I);
    static const double c0[3] = {0.02, 0.31, -0.05};
    static const double I0[6] = {0.9, 0.2, 0.85, 0.03, -0.01, 0.02};
    assert_close(m, 12, 1e-14, 0);
    for (int a = 0; a < 3; a++)
        assert_close(c[a], c0[a], 1e-15, 1);
    for (int a = 0; a < 6; a++)
        assert_close(I[a], I0[a], 1e-14, 1);
    // hand and TCP: positions relative to the arm frame unchanged
    double (*T)[16] = malloc(t.nbody * sizeof *T), tcp[16];
    double q[7] = {0.3, 0, 0, 0, 0, 0, 0};
    fk(&t, q, T, tcp);
    double cq = cos(0.3), sq = sin(0.3);
    assert_close(T[6][7], 0.6 * cq - 0.01 * sq, 1e-14, 1);
    assert_close(T[6][11], 0.6 * sq + 0.01 * cq, 1e-14, 1);
    assert_close(tcp[7], 0.65 * cq, 1e-14, 1);
    free(T);
    fm_topo_free(&t);
    unlink(path);
    rmdir(dir);
}

// end to end through the generated dynamics: the segmented tx200 and the
// same file without `segments` have the same rigid M and gravity forces,
// and the flexible model's actuated block equals the rigid model
static void test_segments_rigid_dynamics(void **state)
{
    (void)state;
    const char *dir = fm_test_tmpdir();
    char path[512];
    snprintf(path, sizeof path, "%s/noseg.yaml", dir);
    FILE *in = fopen(fm_test_src("models/tx200.yaml"), "r");
    FILE *out = fopen(path, "w");
    assert_non_null(in);
    assert_non_null(out);
    char line[512];
    while (fgets(line, sizeof line, in))
        if (!strstr(line, "segments:"))
            fputs(line, out);
    fclose(in);
    fclose(out);

    fm_load_opts opts = {FM_BACKEND_TCC, NULL, 0};
    fm_error err = {0};
    fm_model *a = fm_model_load(fm_test_src("models/tx200.yaml"), &opts,
                                &err);
    if (!a) {
        print_error("%s\n", err.msg);
        fail();
    }
    fm_model *b = fm_model_load(path, &opts, &err);
    assert_non_null(b);
    assert_int_equal(a->ndof, 40);
    assert_int_equal(b->ndof, 24);
    assert_int_equal(a->nact, 6);
    assert_int_equal(b->nact, 6);

    fm_topo t;
    load_ok("models/tx200.yaml", &t);
    const double *q = t.pose[0].q; // milling
    int nw = a->rigid.nwork > b->rigid.nwork ? a->rigid.nwork
                                             : b->rigid.nwork;
    if (a->flex.nwork > nw)
        nw = a->flex.nwork;
    double *w = calloc(nw + 1, sizeof *w);
    double Ma[36], Mb[36], ga[6], gb[6], *Mf = calloc(1600, sizeof *Mf);
    a->rigid.fn[FM_MASS](q, NULL, a->param_default, Ma, w);
    b->rigid.fn[FM_MASS](q, NULL, b->param_default, Mb, w);
    a->rigid.fn[FM_F_GRAVITY](q, NULL, a->param_default, ga, w);
    b->rigid.fn[FM_F_GRAVITY](q, NULL, b->param_default, gb, w);
    for (int i = 0; i < 36; i++)
        assert_close(Ma[i], Mb[i], 1e-12, 1e-9 * Ma[0]);
    for (int i = 0; i < 6; i++)
        assert_close(ga[i], gb[i], 1e-12, 1e-9 * fabs(gb[1]));
    double qf[40] = {0};
    for (int i = 0; i < 6; i++)
        qf[a->act_dof[i]] = q[i];
    a->flex.fn[FM_MASS](qf, NULL, a->param_default, Mf, w);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            assert_close(Mf[40 * a->act_dof[i] + a->act_dof[j]],
                         Ma[6 * i + j], 1e-12, 1e-9 * Ma[0]);
    free(Mf);
    free(w);
    fm_topo_free(&t);
    fm_model_free(a);
    fm_model_free(b);
    unlink(path);
    rmdir(dir);
}

static void test_inertia_check(void **state)
{
    (void)state;
    const char *why;
    static const double good[][6] = {
        {1, 1, 1, 0, 0, 0}, {1, 1, 2, 0, 0, 0}, {0.9, 0.2, 0.85, 0.03, 0, 0},
        {0, 1, 1, 0, 0, 0}, // a thin rod: positive semi-definite, physical
        {0, 0, 0, 0, 0, 0}, // a point mass
    };
    static const double bad[][6] = {
        {1, 1, 2.01, 0, 0, 0}, {1, 1, 1, 1, 0, 0}, {-1, 1, 1, 0, 0, 0},
        {1, 1, 1, 2, 0, 0}, {1, 1, NAN, 0, 0, 0},
        {1, 1, 1.5, 0.9, 0, 0}, // PD, but the principal moments do not obey
    };
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
        assert_int_equal(fm_inertia_check(good[i], &why), 0);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(fm_inertia_check(bad[i], &why), -1);
}

//---- robustness ----

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc(n + 1);
    assert_int_equal(fread(buf, 1, n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return buf;
}

// mutated copies of the shipped models never crash the reader, and every
// failure is a positioned bad-input message with the topology left empty
static void test_mutations_never_crash(void **state)
{
    (void)state;
    static const char *const models[] = {"models/tx200.yaml",
                                         "models/planar2r_flex.yaml",
                                         "tests/data/models/tree.yaml"};
    static const char alphabet[] = ":[]{},-#'\"\n\t &*!|>?%@`0123456789.eE"
                                   "+-/()pixyzkdabc_";
    const char *dir = fm_test_tmpdir();
    char path[512], head[600];
    snprintf(path, sizeof path, "%s/m.yaml", dir);
    snprintf(head, sizeof head, "%s:", path);
    uint64_t s = 99;
    int nok = 0, nbad = 0;
    for (int m = 0; m < 3; m++) {
        size_t len;
        char *orig = slurp(fm_test_src(models[m]), &len);
        char *buf = malloc(len + 64);
        for (int it = 0; it < 150; it++) {
            memcpy(buf, orig, len);
            size_t n = len;
            int edits = 1 + (int)fm_test_rand(&s, 0, 3);
            for (int e = 0; e < edits && n > 1; e++) {
                size_t at = (size_t)fm_test_rand(&s, 0, (double)n);
                int kind = (int)fm_test_rand(&s, 0, 4);
                if (kind == 0) {        // replace a byte
                    buf[at] = alphabet[(int)fm_test_rand(
                        &s, 0, sizeof alphabet - 1)];
                } else if (kind == 1) { // delete a run
                    size_t k = 1 + (size_t)fm_test_rand(&s, 0, 12);
                    if (at + k > n)
                        k = n - at;
                    memmove(buf + at, buf + at + k, n - at - k);
                    n -= k;
                } else if (kind == 2) { // insert a byte
                    memmove(buf + at + 1, buf + at, n - at);
                    buf[at] = alphabet[(int)fm_test_rand(
                        &s, 0, sizeof alphabet - 1)];
                    n++;
                } else {                // truncate
                    n = at;
                }
            }
            FILE *f = fopen(path, "wb");
            assert_non_null(f);
            fwrite(buf, 1, n, f);
            fclose(f);
            fm_topo t;
            fm_error err = {0};
            int rc = fm_topo_read_yaml(path, &t, &err);
            if (rc == 0) {
                nok++;
                fm_topo_free(&t);
                continue;
            }
            nbad++;
            assert_int_equal(rc, FM_BADINPUT);
            if (err.code != FM_BADINPUT ||
                strncmp(err.msg, head, strlen(head)) != 0) {
                print_error("mutation %d of %s: code %d \"%s\"\n", it,
                            models[m], err.code, err.msg);
                fail();
            }
            assert_null(t.body);
        }
        free(buf);
        free(orig);
    }
    assert_true(nbad > 100); // the mutations do break files
    (void)nok;
    unlink(path);
    rmdir(dir);
}

//---- bad input ----

static void test_bad_inputs(void **state)
{
    (void)state;
    static const struct { const char *file, *where, *what; } cases[] = {
        {"bad_unknown_key", "6:5", "unknown key 'masss'"},
        {"bad_top_key", "9:1", "unknown key 'gravitation'"},
        {"bad_missing_parent", "3:5", "missing 'parent'"},
        {"bad_wrong_type", "6:11", "expected a number, got a list"},
        {"bad_number", "6:11", "bad number '1kg'"},
        {"bad_mass_nonpositive", "6:11", "a mass must be positive"},
        {"bad_inertia_not_pd", "7:14", "not positive semi-definite"},
        {"bad_inertia_triangle", "7:14", "triangle inequality"},
        {"bad_inertia_no_mass", "6:14", "'inertia' without a 'mass'"},
        {"bad_axis_zero", "5:35", "non-zero direction"},
        {"bad_unknown_parent", "4:13", "unknown parent 'bas'"},
        {"bad_cycle", "9:13", "body 'b' is part of a cycle"},
        {"bad_duplicate_body", "8:11", "duplicate body name 'a' (first at "
                                       "line 3)"},
        {"bad_sugar_clash", "9:5", "body name 'a_t' is used twice"},
        {"bad_ident_keyword", "3:11", "invalid name 'while'"},
        {"bad_ident_reserved", "3:11", "invalid name 'qd'"},
        {"bad_ident_model", "1:7", "invalid name '3dof'"},
        {"bad_base_name", "3:11", "'base' names the world frame"},
        {"bad_unactuated_no_k", "5:12", "needs a stiffness 'k'"},
        {"bad_unactuated_no_d", "5:12", "missing 'd'"},
        {"bad_stiffness_zero", "5:66", "a stiffness must be positive"},
        {"bad_armature_unactuated", "6:36", "an armature belongs to an "
                                            "actuated joint"},
        {"bad_k_on_actuated", "5:49", "'k' and 'd' belong to an unactuated"},
        {"bad_pose_length", "10:7", "pose 'p1' needs 1 values"},
        {"bad_tcp_body", "8:13", "unknown TCP body 'b'"},
        {"bad_no_dof", "3:3", "no degree of freedom"},
        {"bad_flex_prismatic", "6:11", "follows an actuated revolute joint"},
        {"bad_flex_two", "6:11", "exactly one of"},
        {"bad_triaxial_missing", "6:22", "missing 'ky'"},
        {"bad_pivot_joint", "5:53", "'pivot' places the tilting springs of "
                                    "a tri-axial flexible joint"},
        {"bad_pivot_torsional", "6:43", "'pivot' belongs to 'triaxial'"},
        {"bad_pivot_number", "7:30", "bad number '1e999': number out of "
                                     "range"},
        {"bad_segments_slender", "8:15", "too small for a split"},
        {"bad_segments_n", "8:19", "integer '1' is out of range [2, 64]"},
        {"bad_mass_param_unknown", "6:19", "unknown parameter 'payload'"},
        {"bad_param_twice", "7:35", "already has a value"},
        {"bad_fixed_axis", "10:26", "unknown key 'axis' (expected one of: "
                                    "type, origin)"},
        {"bad_mdh_and_xyz", "5:62", "'mdh' replaces 'xyz' and 'rpy'"},
        {"bad_joint_type", "5:19", "unknown value 'rotary'"},
        {"bad_duplicate_key", "7:5", "duplicate key 'mass'"},
        {"bad_syntax", "6:5", "did not find expected ',' or '}'"},
        {"bad_empty", "1:1", "empty document"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char rel[128], head[700];
        snprintf(rel, sizeof rel, "tests/data/models/%s.yaml", cases[i].file);
        const char *path = fm_test_src(rel);
        snprintf(head, sizeof head, "%s:%s: ", path, cases[i].where);
        fm_topo t;
        memset(&t, 0xab, sizeof t);
        fm_error err = {0};
        int rc = fm_topo_read_yaml(path, &t, &err);
        if (rc != FM_BADINPUT || err.code != FM_BADINPUT ||
            strncmp(err.msg, head, strlen(head)) != 0 ||
            !strstr(err.msg, cases[i].what)) {
            print_error("%s: expected \"%s%s\", got rc %d code %d \"%s\"\n",
                        cases[i].file, head, cases[i].what, rc, err.code,
                        err.msg);
            fail();
        }
        // left empty
        assert_null(t.body);
        assert_int_equal(t.nbody, 0);
        assert_null(t.param);
        assert_null(t.pose);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tx200_counts),
        cmocka_unit_test(test_tx200_poses),
        cmocka_unit_test(test_tx200_pivot),
        cmocka_unit_test(test_mdh_and_rpy),
        cmocka_unit_test(test_planar_and_toolmass),
        cmocka_unit_test(test_dfs_order),
        cmocka_unit_test(test_rigid_copy),
        cmocka_unit_test(test_segments_preserve_link),
        cmocka_unit_test(test_segments_general),
        cmocka_unit_test(test_segments_rigid_dynamics),
        cmocka_unit_test(test_inertia_check),
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_mutations_never_crash),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
