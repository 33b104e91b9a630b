/* cmd_inspect.c: `flexmill inspect`: what the generator made of a model:
 * DOFs, op counts, the sparsity of M, one entry's equations, and the
 * static TCP stiffness that the springs give */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/cli_model.h"
#include "generator/dyn.h"
#include "generator/emit.h"

// LAPACK: Cholesky solve of a symmetric positive definite system
void dposv_(const char *uplo, const int *n, const int *nrhs, double *a,
            const int *lda, double *b, const int *ldb, int *info);

// the --help text
static void help(void)
{
    printf(
"usage: flexmill inspect MODEL.yaml [options]\n"
"\n"
"Show what the generator makes of a model: the DOFs (index, name, joint\n"
"type, actuated or not, flexibility kind, spring and damper parameters,\n"
"position, velocity and effort limits), the mimic joints and the joint\n"
"damping and friction parameters,\n"
"the operation counts of every generated function, the sparsity pattern\n"
"of M ('#' an entry, '.' a structural zero: an expression that is the\n"
"constant 0), and optionally the equations of one entry.\n"
"\n"
"options:\n"
"  --rigid           the rigid model (unactuated DOFs frozen at zero)\n"
"  --entry E         print the generated statements of one entry, e.g.\n"
"                    'M[1][2]', 'h[0]', 'F_gravity[3]', 'F_spring[2]',\n"
"                    'tcp_pose[0]', 'J_tcp[2][4]', 'Jdqd_tcp[5]', 'com[0][2]'\n"
"  --stiffness       the static translational TCP stiffness at a pose: the\n"
"                    compliance C = sum over unactuated DOFs u of\n"
"                    J_u J_u^T / k_u (J_u: translational rows of J_tcp's\n"
"                    column u), shown as 1/C_ii in N/um along base x, y, z\n"
"                    and as K = C^-1, for the joints' springs only, the\n"
"                    links' only, and all\n"
"  --pose NAME       the pose for --stiffness (default: the first pose)\n"
"  --q Q1,..         or positions: all DOFs, or the actuated ones\n"
"  --param NAME=V    override a parameter (e.g. a stiffness)\n"
"\n"
"exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

//---- DOFs and ops ----

// the YAML spelling of a joint type
static const char *joint_name(enum fm_joint j)
{
    return j == FM_JOINT_REVOLUTE ? "revolute"
         : j == FM_JOINT_PRISMATIC ? "prismatic" : "fixed";
}

// what an unactuated DOF's spring stands for
static const char *flex_name(enum fm_flex f)
{
    return f == FM_FLEX_JOINT ? "joint" : f == FM_FLEX_LINK ? "link" : "-";
}

// "k_j2=1.5e+06" or "-"
static void param_label(const fm_topo *t, int k, char *buf, size_t size)
{
    if (k < 0 || k >= t->nparam)
        snprintf(buf, size, "-");
    else
        snprintf(buf, size, "%s=%g", t->param[k].name, t->param[k].value);
}

// "[lo, hi] v e" of a DOF's limits, "-" for each that is absent
static void limit_label(const fm_body *y, char *buf, size_t size)
{
    char p[64] = "-", v[32] = "-", e[32] = "-";
    if (y->limits & FM_LIMIT_POS)
        snprintf(p, sizeof p, "[%g, %g]", y->q_lo, y->q_hi);
    if (y->limits & FM_LIMIT_VEL)
        snprintf(v, sizeof v, "%g", y->qd_max);
    if (y->limits & FM_LIMIT_EFFORT)
        snprintf(e, sizeof e, "%g", y->tau_max);
    snprintf(buf, size, "%-22s %-9s %s", p, v, e);
}

// one row per DOF, with spring and damper parameters and joint limits;
// then the mimic joints and the joint damping and friction parameters
static void print_dofs(const fm_topo *t)
{
    printf("%-4s %-20s %-9s %-10s %-5s %-26s %-26s %-22s %-9s %s\n", "dof",
           "name", "joint", "", "flex", "stiffness", "damping", "position",
           "velocity", "effort");
    for (int b = 0; b < t->nbody; b++) {
        int i = fm_topo_dof_of_body(t, b);
        if (i < 0)
            continue;
        const fm_body *y = &t->body[b];
        char k[96] = "-", d[96] = "-", lim[96];
        if (!y->actuated) {
            param_label(t, y->k_param, k, sizeof k);
            param_label(t, y->d_param, d, sizeof d);
        }
        limit_label(y, lim, sizeof lim);
        printf("%-4d %-20s %-9s %-10s %-5s %-26s %-26s %s\n", i, y->name,
               joint_name(y->joint), y->actuated ? "actuated" : "unactuated",
               y->actuated ? "-" : flex_name(y->flex), k, d, lim);
    }
    for (int b = 0; b < t->nbody; b++) {
        const fm_body *y = &t->body[b];
        if (y->mimic && y->joint != FM_JOINT_FIXED)
            printf("mimic %-20s %-9s = %g q[%d] %+g (follows %s, no DOF)\n",
                   y->name, joint_name(y->joint), y->mimic_mult,
                   fm_topo_dof_of_body(t, y->mimic_of), y->mimic_off,
                   t->body[y->mimic_of].name);
    }
    for (int i = 0; i < t->nparam; i++)
        if (t->param[i].kind == FM_PARAM_JOINT_DAMPING ||
            t->param[i].kind == FM_PARAM_FRICTION)
            printf("joint %s %s = %g (p[%d]; the kernels leave it to the "
                   "simulation)\n", t->param[i].kind == FM_PARAM_FRICTION
                   ? "friction" : "damping", t->param[i].name,
                   t->param[i].value, i);
}

// op counts of every generated function, as emitted
static void print_ops(const fm_code *c)
{
    printf("\nop counts of %s (work array: %d doubles)\n", c->prefix,
           c->nwork);
    printf("%-10s %8s %8s %6s %6s %6s %8s\n", "function", "add", "mul", "div",
           "trig", "other", "total");
    for (int k = 0; k < FM_NQUANT; k++) {
        const fm_ops *o = &c->ops[k];
        printf("%-10s %8ld %8ld %6ld %6ld %6ld %8ld\n", fm_quantity_name[k],
               o->add, o->mul, o->div, o->trig, o->other,
               o->add + o->mul + o->div + o->trig + o->other);
    }
}

// '#' for an entry that can be nonzero, '.' for a structural zero
static void print_sparsity(const fm_dyn *d)
{
    int n = d->ndof, zeros = 0;
    printf("\nsparsity of M (%d x %d):\n", n, n);
    for (int i = 0; i < n; i++) {
        printf("  ");
        for (int j = 0; j < n; j++) {
            int z = fm_ex_is_zero(d->pool, d->out[FM_MASS][i * n + j]);
            zeros += z;
            putchar(z ? '.' : '#');
        }
        putchar('\n');
    }
    printf("structural zeros: %d of %d entries\n", zeros, n * n);
}

//---- entries ----

// "M[1][2]" -> quantity and flat index; -1 if malformed or out of range
static int parse_entry(const char *s, const fm_dyn *d, enum fm_quantity *q,
                       int *index)
{
    const char *br = strchr(s, '[');
    if (!br)
        return -1;
    size_t len = (size_t)(br - s);
    int k = -1;
    for (int i = 0; i < FM_NQUANT; i++)
        if (strlen(fm_quantity_name[i]) == len &&
            !strncmp(s, fm_quantity_name[i], len))
            k = i;
    if ((len == 1 && s[0] == 'M') || (len == 3 && !strncmp(s, "tcp", 3)))
        k = s[0] == 'M' ? FM_MASS : FM_TCP_POSE;
    if (k < 0)
        return -1;
    int idx[2], n = 0;
    const char *p = br;
    while (*p == '[' && n < 2) {
        char *end;
        long v = strtol(p + 1, &end, 10);
        if (end == p + 1 || *end != ']' || v < 0 || v > 1000000)
            return -1;
        idx[n++] = (int)v;
        p = end + 1;
    }
    if (*p)
        return -1;
    int cols = k == FM_MASS || k == FM_J_TCP ? d->ndof : k == FM_COM ? 3 : 0;
    int flat = idx[0];
    if (n == 2) {
        if (!cols || idx[1] >= cols)
            return -1;
        flat = idx[0] * cols + idx[1];
    }
    if (flat >= d->nout[k])
        return -1;
    *q = k;
    *index = flat;
    return 0;
}

//---- stiffness ----

// C = sum over the unactuated DOFs of the group of J_u J_u^T / k_u
static int compliance(const fm_topo *t, const double *J, const double *p,
                      int group, double C[9])
{
    int n = fm_topo_ndof(t), count = 0;
    memset(C, 0, 9 * sizeof *C);
    for (int b = 0; b < t->nbody; b++) {
        int u = fm_topo_dof_of_body(t, b);
        const fm_body *y = &t->body[b];
        if (u < 0 || y->actuated || y->k_param < 0 ||
            (group && (int)y->flex != group))
            continue;
        double k = p[y->k_param];
        count++;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                C[r * 3 + c] += J[r * n + u] * J[c * n + u] / k;
    }
    return count;
}

// directional stiffness 1/C_ii in N/um, inf where C_ii = 0
static void print_stiffness_row(const char *label, const double C[9], int count)
{
    printf("  %-18s", label);
    if (!count) {
        printf(" no such DOFs (rigid)\n");
        return;
    }
    for (int i = 0; i < 3; i++) {
        double c = C[i * 3 + i];
        if (c > 0)
            printf(" %14.6g", 1e-6 / c);
        else
            printf(" %14s", "inf");
    }
    printf("\n");
}

// K = C^-1 by Cholesky; says so when C is singular (stiff along some axis)
static void print_K(const char *label, const double C[9], int count)
{
    if (!count)
        return;
    double A[9], K[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(A, C, sizeof A);
    int n = 3, info;
    dposv_("L", &n, &n, A, &n, K, &n, &info);
    printf("\n  K = C^-1, %s [N/um]:", label);
    if (info != 0) {
        printf(" C is singular (rank < 3): rigid along some direction\n");
        return;
    }
    printf("\n");
    for (int r = 0; r < 3; r++)
        printf("    %14.6g %14.6g %14.6g\n", 1e-6 * K[r * 3],
               1e-6 * K[r * 3 + 1], 1e-6 * K[r * 3 + 2]);
}

// compile, set the pose, and print the three groups' stiffness
static int print_stiffness(const fm_topo *t, const cli_state *st)
{
    fm_error err = {0};
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, 0};
    fm_model *m = fm_model_build(t, &opts, NULL, &err);
    if (!m)
        return cli_report(&err);
    fm_data *d = fm_data_new(m, &err);
    int rc = FM_FAIL;
    const char *pose;
    if (!d) {
        rc = cli_report(&err);
        goto done;
    }
    if ((rc = cli_state_apply("inspect", st, m, d, &pose)))
        goto done;
    const double *J = fm_data_eval(m, d, 0, FM_J_TCP);
    static const struct {
        const char *label;
        int group;
    } groups[] = {{"joints only", FM_FLEX_JOINT},
                  {"links only", FM_FLEX_LINK},
                  {"all", 0}};
    double C[3][9];
    int count[3];
    printf("\nstatic TCP stiffness at %s%s (translational, base frame)\n",
           pose ? "pose " : "the given q", pose ? pose : "");
    printf("  %-18s %14s %14s %14s\n", "springs", "kx [N/um]", "ky [N/um]",
           "kz [N/um]");
    for (int g = 0; g < 3; g++) {
        count[g] = compliance(t, J, d->p, groups[g].group, C[g]);
        print_stiffness_row(groups[g].label, C[g], count[g]);
    }
    for (int g = 0; g < 3; g++)
        print_K(groups[g].label, C[g], count[g]);
    rc = FM_OK;
done:
    fm_data_free(d);
    fm_model_free(m);
    return rc;
}

//---- command ----

// parse, generate, print; --stiffness also compiles
int cmd_inspect(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    const char *path = NULL, *entry = NULL;
    cli_state st = {0};
    int stiffness = 0;
    for (int i = 1; i < argc; i++) {
        int r = cli_state_opt("inspect", argc, argv, &i, &st);
        if (r < 0)
            return FM_BADINPUT;
        if (r > 0)
            continue;
        if (!strcmp(argv[i], "--stiffness"))
            stiffness = 1;
        else if ((r = cli_opt(argc, argv, &i, "--entry", &entry)) != 0) {
            if (r < 0)
                return cli_usage_error("inspect", "--entry needs a value");
        } else if (argv[i][0] == '-' && argv[i][1])
            return cli_usage_error("inspect", "unknown option '%s'", argv[i]);
        else if (path)
            return cli_usage_error("inspect", "one model only");
        else
            path = argv[i];
    }
    if (!path)
        return cli_usage_error("inspect", "no model file given");
    if (stiffness && st.rigid)
        return cli_usage_error("inspect", "--stiffness needs the flexible "
                               "model (the rigid one has no springs)");
    if ((st.q || st.qd || st.pose || st.nparam) && !stiffness)
        return cli_usage_error("inspect", "--q, --pose and --param only "
                               "apply to --stiffness");

    fm_error err = {0};
    fm_topo t, rt;
    fm_dyn d;
    fm_code c;
    memset(&t, 0, sizeof t);
    memset(&rt, 0, sizeof rt);
    memset(&d, 0, sizeof d);
    memset(&c, 0, sizeof c);
    int rc = FM_OK;
    if (cli_read_topo(path, &t, &err) ||
        (st.rigid && fm_topo_rigid(&t, &rt, &err))) {
        rc = cli_report(&err);
        goto done;
    }
    const fm_topo *tv = st.rigid ? &rt : &t;
    if (fm_dyn_build(tv, &d, &err) || fm_generate(&t, st.rigid, NULL, &c, &err)) {
        rc = cli_report(&err);
        goto done;
    }
    enum fm_quantity q = FM_MASS;
    int index = 0;
    if (entry && parse_entry(entry, &d, &q, &index)) {
        rc = cli_usage_error("inspect", "--entry '%s': not an entry of this "
                             "model (e.g. 'M[0][1]', 'h[0]', 'J_tcp[2][0]')",
                             entry);
        goto done;
    }
    int nact = 0;
    for (int b = 0; b < tv->nbody; b++)
        nact += fm_body_is_dof(&tv->body[b]) && tv->body[b].actuated;
    printf("model %s (%s): %d DOF, %d actuated, %d parameters, %d bodies "
           "with mass\n\n", tv->name, st.rigid ? "rigid" : "flexible", d.ndof,
           nact, tv->nparam, d.nbody);
    print_dofs(tv);
    print_ops(&c);
    print_sparsity(&d);
    if (entry) {
        printf("\n%s:\n", entry);
        if (fm_emit_entry(&d, q, index, stdout)) {
            fprintf(stderr, "flexmill inspect: cannot print %s\n", entry);
            rc = FM_FAIL;
            goto done;
        }
    }
    if (stiffness)
        rc = print_stiffness(&t, &st);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "flexmill inspect: cannot write the output\n");
        rc = FM_FAIL;
    }
done:
    fm_code_free(&c);
    fm_dyn_free(&d);
    fm_topo_free(&rt);
    fm_topo_free(&t);
    return rc;
}
