/* test_stiffness.c: the static translational TCP compliance that the
 * springs give, C = sum over the unactuated DOFs u of J_u J_u^T / k_u
 * (J_u: the translational rows of the compiled J_tcp's column u, at zero
 * deflection), as `flexmill inspect --stiffness` reports it:
 *  - a tri-axial joint whose pivot is moved along its axis, against the
 *    closed form (lever arm)^2 / k and the general (w x r)(w x r)^T / k;
 *  - the TX200 figures that docs/models.md quotes, read from the page. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "load/load.h"
#include "generator/topo.h"

//---- helpers ----

// a model read from a file and compiled (libtcc), with its data
typedef struct compiled {
    fm_topo t;
    fm_model *m;
    fm_data *d;
} compiled;

static void build(const char *path, compiled *c)
{
    fm_error err = {0};
    if (fm_topo_read_yaml(path, &c->t, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, 0};
    c->m = fm_model_build(&c->t, &opts, NULL, &err);
    if (!c->m) {
        print_error("%s: %s\n", path, err.msg);
        fail();
    }
    c->d = fm_data_new(c->m, &err);
    assert_non_null(c->d);
}

static void unbuild(compiled *c)
{
    fm_data_free(c->d);
    fm_model_free(c->m);
    fm_topo_free(&c->t);
}

// C of the springs of one group (FM_FLEX_JOINT, FM_FLEX_LINK; 0: all) at
// c->d->q and the default parameters; returns the number of springs
static int compliance(compiled *c, int group, double C[9])
{
    const double *J = fm_data_eval(c->m, c->d, 0, FM_J_TCP);
    int n = c->m->ndof, count = 0;
    memset(C, 0, 9 * sizeof *C);
    for (int b = 0; b < c->t.nbody; b++) {
        const fm_body *y = &c->t.body[b];
        int u = fm_topo_dof_of_body(&c->t, b);
        if (u < 0 || y->actuated || (group && (int)y->flex != group))
            continue;
        double k = c->d->p[y->k_param];
        for (int r = 0; r < 3; r++)
            for (int s = 0; s < 3; s++)
                C[3 * r + s] += J[r * n + u] * J[s * n + u] / k;
        count++;
    }
    return count;
}

// rotation by angle q about unit axis e (Rodrigues), row-major
static void rot_axis(const double e[3], double q, double R[9])
{
    double c = cos(q), s = sin(q), v = 1 - c;
    double x = e[0], y = e[1], z = e[2];
    double M[9] = {c + x * x * v,     x * y * v - z * s, x * z * v + y * s,
                   y * x * v + z * s, c + y * y * v,     y * z * v - x * s,
                   z * x * v - y * s, z * y * v + x * s, c + z * z * v};
    memcpy(R, M, sizeof M);
}

static void mat_vec(const double R[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

//---- a tilting joint with a pivot ----

static const double KZ = 2e5, KX = 3e5, KY = 5e5;
static const double ARM_COM[3] = {0.1, -0.05, 0.4};

// one actuated revolute joint about unit axis e at the origin, tri-axial
// springs KZ, KX, KY turning about the point a*e (no 'pivot' key when
// !has_pivot), a 20 kg arm with its CoM at ARM_COM and a rigid 5 kg tool
// at `tool` (arm frame) carrying the TCP
static void write_arm(const char *path, const double e[3], int has_pivot,
                      double a, const double tool[3])
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    char pv[64] = "";
    if (has_pivot)
        snprintf(pv, sizeof pv, ", pivot: %.17g", a);
    fprintf(f,
            "name: arm\n"
            "bodies:\n"
            "  - name: arm\n"
            "    parent: base\n"
            "    joint: {type: revolute, axis: [%.17g, %.17g, %.17g]}\n"
            "    flex: {triaxial: {kz: %g, kx: %g, ky: %g, dz: 1, dx: 1, "
            "dy: 1%s}}\n"
            "    mass: 20\n"
            "    com: [%.17g, %.17g, %.17g]\n"
            "    inertia: {xx: 0.5, yy: 0.6, zz: 0.3}\n"
            "  - name: tool\n"
            "    parent: arm\n"
            "    joint: {type: fixed, origin: {xyz: [%.17g, %.17g, %.17g]}}\n"
            "    mass: 5\n"
            "tcp: {body: tool}\n",
            e[0], e[1], e[2], KZ, KX, KY, pv, ARM_COM[0], ARM_COM[1],
            ARM_COM[2], tool[0], tool[1], tool[2]);
    assert_int_equal(fclose(f), 0);
}

// C of the arm at actuated angle q0, its TCP position and its arm's CoM
static void arm_compliance(const char *path, double q0, double C[9],
                           double tcp[3], double com[3])
{
    compiled c;
    build(path, &c);
    assert_int_equal(c.m->ndof, 4);
    memset(c.d->q, 0, c.m->ndof * sizeof *c.d->q);
    c.d->q[0] = q0;
    assert_int_equal(compliance(&c, FM_FLEX_JOINT, C), 3);
    memcpy(tcp, fm_data_eval(c.m, c.d, 0, FM_TCP_POSE), 3 * sizeof *tcp);
    memcpy(com, fm_data_eval(c.m, c.d, 0, FM_COM), 3 * sizeof *com);
    unbuild(&c);
}

// the closed form: the springs turn about z, x, y of the joint frame
// (turned by q0 about e) through the pivot a*e, so spring axis w moves the
// TCP at r from the pivot by w x r per radian: C = sum (w x r)(w x r)^T / k
static void arm_expected(const double e[3], double a, double q0,
                         const double tool[3], double C[9], double tcp[3])
{
    static const double ax[3][3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
    const double k[3] = {KZ, KX, KY};
    double R[9], r[3];
    rot_axis(e, q0, R);
    mat_vec(R, tool, tcp);
    for (int i = 0; i < 3; i++)
        r[i] = tcp[i] - a * e[i];
    memset(C, 0, 9 * sizeof *C);
    for (int s = 0; s < 3; s++) {
        double w[3], v[3];
        mat_vec(R, ax[s], w);
        v[0] = w[1] * r[2] - w[2] * r[1];
        v[1] = w[2] * r[0] - w[0] * r[2];
        v[2] = w[0] * r[1] - w[1] * r[0];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                C[3 * i + j] += v[i] * v[j] / k[s];
    }
}

static void assert_mat_close(const double A[9], const double B[9])
{
    double scale = 0;
    for (int i = 0; i < 9; i++)
        scale = fmax(scale, fabs(B[i]));
    for (int i = 0; i < 9; i++)
        assert_close(A[i], B[i], 1e-10, scale);
}

// a joint on z with the TCP on its axis L above: only the tilting springs
// move it, by the lever arm from the pivot, L - a; the pivot leaves the
// geometry at rest (TCP, CoM) as it was
static void test_pivot_lever_arm(void **state)
{
    (void)state;
    static const double ez[3] = {0, 0, 1};
    const double L = 0.8, tool[3] = {0, 0, L};
    const double pivots[] = {0, -0.3, 0.5, -0.8};
    char path[512];
    const char *dir = fm_test_tmpdir();
    snprintf(path, sizeof path, "%s/arm.yaml", dir);
    double C0[9], tcp0[3], com0[3];
    write_arm(path, ez, 0, 0, tool); // no key: the joint origin
    arm_compliance(path, 0, C0, tcp0, com0);
    assert_close(C0[0], L * L / KY, 1e-12, 0);
    assert_close(C0[4], L * L / KX, 1e-12, 0);
    for (size_t p = 0; p < sizeof pivots / sizeof pivots[0]; p++) {
        double a = pivots[p], h = L - a, C[9], tcp[3], com[3];
        write_arm(path, ez, 1, a, tool);
        arm_compliance(path, 0, C, tcp, com);
        // rotation about x moves the TCP along y, about y along x
        const double E[9] = {h * h / KY, 0, 0, 0, h * h / KX, 0, 0, 0, 0};
        assert_mat_close(C, E);
        for (int i = 0; i < 3; i++) {
            assert_close(tcp[i], tcp0[i], 1e-14, 1);
            assert_close(com[i], com0[i], 1e-14, 1);
        }
    }
    unlink(path);
    rmdir(dir);
}

// a skewed axis, a turned joint and an offset TCP: the full 3 x 3 C
static void test_pivot_general(void **state)
{
    (void)state;
    const double e[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}; // unit
    const double tool[3] = {0.3, -0.2, 0.9}, q0 = 0.7;
    char path[512];
    const char *dir = fm_test_tmpdir();
    snprintf(path, sizeof path, "%s/arm.yaml", dir);
    const double pivots[] = {0, 0.45, -1.2};
    for (size_t p = 0; p < sizeof pivots / sizeof pivots[0]; p++) {
        double a = pivots[p], C[9], E[9], tcp[3], etcp[3], com[3], R[9],
               ecom[3];
        write_arm(path, e, 1, a, tool);
        arm_compliance(path, q0, C, tcp, com);
        arm_expected(e, a, q0, tool, E, etcp);
        assert_mat_close(C, E);
        rot_axis(e, q0, R);
        mat_vec(R, ARM_COM, ecom);
        for (int i = 0; i < 3; i++) {
            assert_close(tcp[i], etcp[i], 1e-13, 1);
            assert_close(com[i], ecom[i], 1e-13, 1);
        }
    }
    // a pivot that is not at the origin does change C: the check can fail
    double C0[9], C1[9], t[3], c[3];
    write_arm(path, e, 1, 0, tool);
    arm_compliance(path, q0, C0, t, c);
    write_arm(path, e, 1, 0.45, tool);
    arm_compliance(path, q0, C1, t, c);
    double diff = 0;
    for (int i = 0; i < 9; i++)
        diff = fmax(diff, fabs(C1[i] - C0[i]));
    assert_true(diff > 1e-3 * fabs(C0[0]));
    unlink(path);
    rmdir(dir);
}

//---- the TX200 figures of docs/models.md ----

// the three rows "| joints only ... | kx | ky | kz |", "| links only",
// "| all" of the stiffness table under `heading`: 0 when all were found
static int doc_rows(const char *path, const char *heading, double k[3][3])
{
    static const char *const label[3] = {"| joints only", "| links only",
                                         "| all "};
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[512];
    int in = 0, found[3] = {0, 0, 0};
    while (fgets(line, sizeof line, f)) {
        if (!strncmp(line, "#", 1))
            in = strstr(line, heading) != NULL;
        for (int g = 0; g < 3 && in; g++) {
            if (strncmp(line, label[g], strlen(label[g])))
                continue;
            // cells 2..4 of "| label | kx | ky | kz |"
            char *p = strchr(line + 1, '|');
            for (int i = 0; i < 3 && p; i++) {
                char *end;
                k[g][i] = strtod(p + 1, &end);
                p = end != p + 1 ? strchr(end, '|') : NULL;
            }
            found[g] += p != NULL;
        }
    }
    fclose(f);
    return found[0] == 1 && found[1] == 1 && found[2] == 1 ? 0 : -1;
}

// 1/C_ii of the joints' springs, the links', and all, at pose milling,
// agree with docs/models.md to 1%
static void test_tx200_documented(void **state)
{
    (void)state;
    double doc[3][3];
    if (doc_rows(fm_test_src("docs/models.md"), "Static stiffness at the "
                 "milling pose", doc)) {
        print_error("docs/models.md: no 'joints only', 'links only' and "
                    "'all' rows under 'Static stiffness at the milling "
                    "pose'\n");
        fail();
    }
    compiled c;
    build(fm_test_src("models/tx200.yaml"), &c);
    const fm_pose *pose = NULL;
    for (int i = 0; i < c.t.npose; i++)
        if (!strcmp(c.t.pose[i].name, "milling"))
            pose = &c.t.pose[i];
    assert_non_null(pose);
    memset(c.d->q, 0, c.m->ndof * sizeof *c.d->q);
    for (int i = 0; i < c.m->nact; i++)
        c.d->q[c.m->act_dof[i]] = pose->q[i];
    static const int group[3] = {FM_FLEX_JOINT, FM_FLEX_LINK, 0};
    static const int count[3] = {18, 16, 34};
    for (int g = 0; g < 3; g++) {
        double C[9];
        assert_int_equal(compliance(&c, group[g], C), count[g]);
        for (int i = 0; i < 3; i++) {
            double k = 1e-6 / C[4 * i]; // N/um
            if (fabs(k - doc[g][i]) > 0.01 * doc[g][i]) {
                print_error("tx200 %s, axis %c: %.4g N/um, docs/models.md "
                            "says %.4g\n", g == 0 ? "joints only"
                            : g == 1 ? "links only" : "all", "xyz"[i], k,
                            doc[g][i]);
                fail();
            }
        }
    }
    unbuild(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pivot_lever_arm),
        cmocka_unit_test(test_pivot_general),
        cmocka_unit_test(test_tx200_documented),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
