/* topo_build.c: in-memory topologies for tests and benchmarks */
#include "topo_build.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

//---- builder ----

// abort on exhaustion: these are test fixtures, not input handling
static void *tb_realloc(void *p, size_t n)
{
    void *q = realloc(p, n ? n : 1);
    if (!q) {
        fprintf(stderr, "topo_build: out of memory\n");
        abort();
    }
    return q;
}

void fm_tb_init(fm_topo *t, const char *name)
{
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "%s", name);
    snprintf(t->source, sizeof t->source, "(topo_build %s)", name);
    t->tcp_body = -1;
    t->gravity[2] = -9.81;
}

int fm_tb_add(fm_topo *t, int parent, enum fm_joint joint, const double *xyz,
              const double *rpy, const double *axis)
{
    t->body = tb_realloc(t->body, (t->nbody + 1) * sizeof *t->body);
    int i = t->nbody++;
    fm_body *b = &t->body[i];
    memset(b, 0, sizeof *b);
    snprintf(b->name, sizeof b->name, "b%d", i);
    b->parent = parent;
    b->joint = joint;
    for (int k = 0; k < 3; k++) {
        b->origin_xyz[k] = xyz ? xyz[k] : 0;
        b->origin_rpy[k] = rpy ? rpy[k] : 0;
    }
    double a[3] = {0, 0, 1};
    if (axis) {
        double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] +
                        axis[2] * axis[2]);
        for (int k = 0; k < 3; k++)
            a[k] = axis[k] / n;
    }
    memcpy(b->axis, a, sizeof a);
    b->actuated = joint != FM_JOINT_FIXED;
    b->flex = FM_FLEX_NONE;
    b->k_param = b->d_param = -1;
    b->mass_param = -1;
    b->line = i + 1;
    b->col = 1;
    return i;
}

void fm_tb_mass(fm_topo *t, int b, double m, const double *com,
                const double *inertia)
{
    fm_body *d = &t->body[b];
    d->mass = m;
    for (int k = 0; k < 3; k++)
        d->com[k] = com ? com[k] : 0;
    for (int k = 0; k < 6; k++)
        d->inertia[k] = inertia ? inertia[k] : 0;
}

int fm_tb_param(fm_topo *t, const char *name, double value,
                enum fm_param_kind kind)
{
    t->param = tb_realloc(t->param, (t->nparam + 1) * sizeof *t->param);
    fm_param *p = &t->param[t->nparam];
    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", name);
    p->value = value;
    p->kind = kind;
    return t->nparam++;
}

int fm_tb_mass_param(fm_topo *t, int b, double m)
{
    char name[32];
    snprintf(name, sizeof name, "m%d", b);
    int k = fm_tb_param(t, name, m, FM_PARAM_MASS);
    t->body[b].mass_param = k;
    t->body[b].mass = m;
    return k;
}

void fm_tb_spring(fm_topo *t, int b, double k, double d, enum fm_flex flex)
{
    char name[32];
    snprintf(name, sizeof name, "k%d", b);
    int ik = fm_tb_param(t, name, k, FM_PARAM_STIFFNESS);
    snprintf(name, sizeof name, "d%d", b);
    int id = fm_tb_param(t, name, d, FM_PARAM_DAMPING);
    fm_body *y = &t->body[b];
    y->actuated = 0;
    y->flex = flex;
    y->k_param = ik;
    y->d_param = id;
}

//---- deterministic numbers ----

// xorshift in [lo, hi): fixtures must not depend on the test's generator
static double tb_rand(uint64_t *s, double lo, double hi)
{
    uint64_t x = *s;
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    *s = x;
    return lo + (hi - lo) * ((x >> 11) * (1.0 / 9007199254740992.0));
}

// a valid inertia about the CoM: principal moments that satisfy the
// triangle inequality, turned by a rotation from three angles
static void tb_inertia(uint64_t *s, double scale, double out[6])
{
    double a = tb_rand(s, 0.5, 1.0), b = tb_rand(s, 0.5, 1.0);
    double c = tb_rand(s, fabs(a - b) + 0.05, a + b - 0.05);
    double d[3] = {a * scale, b * scale, c * scale};
    double r = tb_rand(s, -3, 3), p = tb_rand(s, -1.5, 1.5),
           y = tb_rand(s, -3, 3);
    double cr = cos(r), sr = sin(r), cp = cos(p), sp = sin(p), cy = cos(y),
           sy = sin(y);
    double q[3][3] = {
        {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
        {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
        {-sp, cp * sr, cp * cr}};
    double m[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m[i][j] = 0;
            for (int k = 0; k < 3; k++)
                m[i][j] += q[i][k] * d[k] * q[j][k];
        }
    out[0] = m[0][0];
    out[1] = m[1][1];
    out[2] = m[2][2];
    out[3] = m[0][1];
    out[4] = m[0][2];
    out[5] = m[1][2];
}

//---- reference models ----

void fm_tb_pendulum(fm_topo *t, double m, double l, double iyy)
{
    static const double y[3] = {0, 1, 0};
    fm_tb_init(t, "pendulum");
    int b = fm_tb_add(t, -1, FM_JOINT_REVOLUTE, NULL, NULL, y);
    double com[3] = {0, 0, -l}, in[6] = {iyy, iyy, 0.5 * iyy, 0, 0, 0};
    fm_tb_mass(t, b, m, com, in);
    t->tcp_body = b;
    t->tcp_xyz[2] = -l;
}

void fm_tb_double_pendulum(fm_topo *t, double m1, double l1, double m2,
                           double l2)
{
    static const double y[3] = {0, 1, 0};
    fm_tb_init(t, "double_pendulum");
    int b1 = fm_tb_add(t, -1, FM_JOINT_REVOLUTE, NULL, NULL, y);
    double c1[3] = {0, 0, -l1}, c2[3] = {0, 0, -l2};
    fm_tb_mass(t, b1, m1, c1, NULL);
    int b2 = fm_tb_add(t, b1, FM_JOINT_REVOLUTE, c1, NULL, y);
    fm_tb_mass(t, b2, m2, c2, NULL);
    t->tcp_body = b2;
    t->tcp_xyz[2] = -l2;
}

void fm_tb_tool_mass(fm_topo *t, double msx, double msy)
{
    static const double x[3] = {1, 0, 0}, y[3] = {0, 1, 0};
    fm_tb_init(t, "tool_mass");
    int sx = fm_tb_add(t, -1, FM_JOINT_PRISMATIC, NULL, NULL, x);
    fm_tb_mass(t, sx, msx, NULL, NULL);
    int sy = fm_tb_add(t, sx, FM_JOINT_PRISMATIC, NULL, NULL, y);
    fm_tb_mass(t, sy, msy, NULL, NULL);
    int ux = fm_tb_add(t, sy, FM_JOINT_PRISMATIC, NULL, NULL, x);
    fm_tb_spring(t, ux, 1e5, 4e3, FM_FLEX_JOINT);
    int uy = fm_tb_add(t, ux, FM_JOINT_PRISMATIC, NULL, NULL, y);
    fm_tb_spring(t, uy, 1e5, 4e3, FM_FLEX_JOINT);
    double in[6] = {0.5, 0.5, 0.2, 0, 0, 0};
    fm_tb_mass(t, uy, 200, NULL, in);
    t->tcp_body = uy;
    t->tcp_xyz[2] = -0.1;
}

void fm_tb_chain(fm_topo *t, int n, enum fm_tb_chain kind)
{
    char name[32];
    snprintf(name, sizeof name, "chain%d%s", n, kind == FM_TB_SKEW ? "s" : "");
    fm_tb_init(t, name);
    uint64_t s = 0x2545f4914f6cdd1dull + (uint64_t)n;
    int parent = -1;
    for (int i = 0; i < n; i++) {
        double xyz[3], rpy[3] = {0, 0, 0}, axis[3] = {0, 0, 1};
        if (kind == FM_TB_DH) {
            // URDF written from DH parameters: every axis is z of its
            // joint frame, consecutive frames turned by +-90 deg about x
            xyz[0] = i ? tb_rand(&s, 0.05, 0.4) : 0;
            xyz[1] = 0;
            xyz[2] = tb_rand(&s, 0.0, 0.3);
            rpy[0] = i ? (i % 2 ? M_PI / 2 : -M_PI / 2) : 0;
        } else {
            for (int k = 0; k < 3; k++) {
                xyz[k] = tb_rand(&s, -0.3, 0.3);
                rpy[k] = tb_rand(&s, -1.5, 1.5);
                axis[k] = tb_rand(&s, -1, 1);
            }
            axis[i % 3] += 1.5; // keep it away from zero
        }
        int b = fm_tb_add(t, parent, FM_JOINT_REVOLUTE, xyz, rpy, axis);
        double com[3], in[6];
        for (int k = 0; k < 3; k++)
            com[k] = tb_rand(&s, -0.1, 0.1);
        double m = tb_rand(&s, 1, 20) / (1 + 0.05 * i);
        tb_inertia(&s, 0.02 * m, in);
        fm_tb_mass(t, b, m, com, in);
        parent = b;
    }
    t->tcp_body = parent;
    t->tcp_xyz[0] = 0.05;
    t->tcp_xyz[2] = 0.12;
    t->tcp_rpy[1] = M_PI / 2;
}

void fm_tb_tree(fm_topo *t)
{
    static const double x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1},
                        xy[3] = {0.6, 0.8, 0};
    uint64_t s = 77;
    double in[6];
    fm_tb_init(t, "tree");
    // a base link welded to the world: mass that nothing moves
    double c0[3] = {0, 0, 0.1};
    int base = fm_tb_add(t, -1, FM_JOINT_FIXED, NULL, NULL, NULL);
    tb_inertia(&s, 0.3, in);
    fm_tb_mass(t, base, 10, c0, in);

    double o1[3] = {0, 0, 0.5}, k1[3] = {0.01, 0.02, 0.1};
    int b1 = fm_tb_add(t, base, FM_JOINT_REVOLUTE, o1, NULL, z);
    tb_inertia(&s, 0.1, in);
    fm_tb_mass(t, b1, 5, k1, in);

    double o2[3] = {0, 0.1, 0.3}, r2[3] = {0.2, 0, 0}, k2[3] = {0.2, 0, 0.02};
    int b2 = fm_tb_add(t, b1, FM_JOINT_REVOLUTE, o2, r2, y);
    tb_inertia(&s, 0.06, in);
    fm_tb_mass(t, b2, 3, k2, in);

    double o3[3] = {0.4, 0, 0}, k3[3] = {0.15, 0.01, 0};
    int b3 = fm_tb_add(t, b2, FM_JOINT_REVOLUTE, o3, NULL, y);
    tb_inertia(&s, 0.04, in);
    fm_tb_mass(t, b3, 2, k3, in);

    // a fixed body with mass on the trunk's tip: folds into b3's frame
    double o4[3] = {0.3, 0, 0.05}, r4[3] = {0.1, 0.2, 0.3},
           k4[3] = {0.02, 0, 0.03};
    int b4 = fm_tb_add(t, b3, FM_JOINT_FIXED, o4, r4, NULL);
    tb_inertia(&s, 0.01, in);
    fm_tb_mass(t, b4, 1.5, k4, in);

    // the branch, from b2
    double o5[3] = {0, 0.2, 0.1}, k5[3] = {0, 0.1, 0};
    int b5 = fm_tb_add(t, b2, FM_JOINT_REVOLUTE, o5, NULL, x);
    tb_inertia(&s, 0.02, in);
    fm_tb_mass(t, b5, 1, k5, in);

    double o6[3] = {0, 0.15, 0}, k6[3] = {0.01, 0.05, -0.02};
    int b6 = fm_tb_add(t, b5, FM_JOINT_PRISMATIC, o6, NULL, xy);
    tb_inertia(&s, 0.01, in);
    fm_tb_mass(t, b6, 0.7, k6, in);

    t->tcp_body = b4;
    t->tcp_xyz[0] = 0.1;
    t->tcp_rpy[2] = 0.4;
}

void fm_tb_triaxial(fm_topo *t, int nseg, int merged)
{
    static const double x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
    uint64_t s = 4242;
    fm_tb_init(t, merged ? "triaxial_merged" : "triaxial");
    int parent = -1;
    for (int i = 0; i < nseg; i++) {
        double o[3] = {0.5, 0, 0}, o0[3] = {0, 0, 0.4};
        double rpy[3] = {i % 2 ? M_PI / 2 : 0, 0, 0};
        int a = fm_tb_add(t, parent, FM_JOINT_REVOLUTE, i ? o : o0, rpy,
                          i % 2 ? y : z);
        t->body[a].armature = 0.3 + 0.1 * i;
        int last = a;
        if (!merged) {
            const double *ax[3] = {z, x, y};
            for (int k = 0; k < 3; k++) {
                last = fm_tb_add(t, last, FM_JOINT_REVOLUTE, NULL, NULL,
                                 ax[k]);
                fm_tb_spring(t, last, 1e6 * (k + 1), 50 + k, FM_FLEX_JOINT);
            }
        }
        double com[3] = {0.25, tb_rand(&s, -0.02, 0.02), 0.03}, in[6];
        tb_inertia(&s, 0.2, in);
        fm_tb_mass(t, last, 8.0 - i, com, in);
        parent = last;
    }
    t->tcp_body = parent;
    t->tcp_xyz[0] = 0.55;
}
