/* cmd_eval.c: `flexmill eval`: every generated quantity at one state */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "cli/cli_model.h"
#include "base/out.h"

// the --help text, with the sign convention
static void help(void)
{
    printf(
"usage: flexmill eval MODEL.yaml [options]\n"
"\n"
"Compile the model's generated dynamics and evaluate, at one state, the\n"
"mass matrix M, the vector h, the forces F_gravity and F_spring, the TCP\n"
"pose, its Jacobian J_tcp and Jdot*qd at the TCP.\n"
"\n"
"options:\n"
"  --q Q1,Q2,..     positions in DOF order (rigid model: the actuated DOFs\n"
"                   only; flexible model: all DOFs, or the actuated ones\n"
"                   with the unactuated at zero deflection)\n"
"  --qd QD1,..      velocities, same layout (default: zero)\n"
"  --pose NAME      a named pose of the model (actuated values, unactuated\n"
"                   zero).  Without --q and --pose: the model's first pose,\n"
"                   or q = 0 if it has none\n"
"  --param NAME=V   override a runtime parameter (repeatable)\n"
"  --rigid          the rigid model (unactuated DOFs frozen at zero)\n"
"  --json           JSON on stdout: ndof, dof, q, qd, params, M, h,\n"
"                   F_gravity, F_spring, tcp {p, R}, J_tcp, Jdqd_tcp\n"
"  --backend B      tcc (default: in memory, instant) or cc (system\n"
"                   compiler, cached shared object)\n"
"\n"
"Sign convention: M(q) qdd + h(q,qd) = F_gravity + F_spring + tau.\n"
"h holds the Coriolis, centrifugal and gyroscopic terms only, gravity is\n"
"in F_gravity = -dV/dq.  The \"bias\" of other libraries (Pinocchio's\n"
"nonLinearEffects, MuJoCo's qfrc_bias) is h - F_gravity.\n"
"Units: SI (m, rad, kg, N, N.m).  J_tcp rows: vx vy vz wx wy wz in the\n"
"base frame; R is the TCP rotation (columns: TCP axes in the base frame).\n"
"\n"
"exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

//---- text ----

// one row per DOF: state and the force vectors
static void print_vec_table(const fm_model *m, int rigid, const fm_data *d)
{
    int n = fm_model_nq(m, rigid);
    const double *q = rigid ? d->qr : d->q, *qd = rigid ? d->qdr : d->qd;
    printf("%-4s %-20s %14s %14s %14s %14s %14s\n", "dof", "name", "q", "qd",
           "h", "F_gravity", "F_spring");
    for (int i = 0; i < n; i++)
        printf("%-4d %-20s %14.6g %14.6g %14.6g %14.6g %14.6g\n", i,
               m->dof_name[fm_model_dof(m, rigid, i)], q[i], qd[i],
               d->out[FM_H][i] + 0.0, d->out[FM_F_GRAVITY][i] + 0.0,
               d->out[FM_F_SPRING][i] + 0.0); // + 0.0: no "-0"
}

// a titled row-major matrix
static void print_mat(const char *title, const double *a, int rows, int cols)
{
    printf("\n%s (%d x %d)\n", title, rows, cols);
    for (int i = 0; i < rows; i++) {
        for (int j = 0; j < cols; j++)
            printf(" %12.6g", a[i * cols + j] + 0.0);
        printf("\n");
    }
}

// everything, for a human
static void print_text(const fm_model *m, int rigid, const fm_data *d,
                       const char *pose)
{
    int n = fm_model_nq(m, rigid);
    printf("model %s (%s, %d DOF)%s%s\n\n", m->name,
           rigid ? "rigid" : "flexible", n, pose ? ", pose " : "",
           pose ? pose : "");
    print_vec_table(m, rigid, d);
    print_mat("M", d->out[FM_MASS], n, n);
    const double *T = d->out[FM_TCP_POSE];
    printf("\nTCP position p: %.9g %.9g %.9g\n", T[0], T[1], T[2]);
    print_mat("TCP rotation R", T + 3, 3, 3);
    print_mat("J_tcp", d->out[FM_J_TCP], 6, n);
    const double *a = d->out[FM_JDQD_TCP];
    printf("\nJdqd_tcp: %.6g %.6g %.6g  %.6g %.6g %.6g\n", a[0], a[1], a[2],
           a[3], a[4], a[5]);
    if (m->nparam) {
        printf("\nparameters:\n");
        for (int i = 0; i < m->nparam; i++)
            printf("  %-20s %.9g\n", m->param_name[i], d->p[i]);
    }
}

//---- JSON ----

// everything, keys as documented in docs/cli.md
static void print_json(const fm_model *m, int rigid, const fm_data *d,
                       const char *pose)
{
    int n = fm_model_nq(m, rigid);
    fm_json j;
    fm_json_init(&j, stdout);
    fm_json_obj(&j, NULL);
    fm_json_str(&j, "model", m->name);
    fm_json_bool(&j, "rigid", rigid);
    if (pose)
        fm_json_str(&j, "pose", pose);
    fm_json_int(&j, "ndof", n);
    fm_json_arr(&j, "dof");
    for (int i = 0; i < n; i++)
        fm_json_str(&j, NULL, m->dof_name[fm_model_dof(m, rigid, i)]);
    fm_json_end_arr(&j);
    fm_json_nums(&j, "q", rigid ? d->qr : d->q, n);
    fm_json_nums(&j, "qd", rigid ? d->qdr : d->qd, n);
    fm_json_obj(&j, "params");
    for (int i = 0; i < m->nparam; i++)
        fm_json_num(&j, m->param_name[i], d->p[i]);
    fm_json_end_obj(&j);
    fm_json_mat(&j, "M", d->out[FM_MASS], n, n);
    fm_json_nums(&j, "h", d->out[FM_H], n);
    fm_json_nums(&j, "F_gravity", d->out[FM_F_GRAVITY], n);
    fm_json_nums(&j, "F_spring", d->out[FM_F_SPRING], n);
    fm_json_obj(&j, "tcp");
    fm_json_nums(&j, "p", d->out[FM_TCP_POSE], 3);
    fm_json_mat(&j, "R", d->out[FM_TCP_POSE] + 3, 3, 3);
    fm_json_end_obj(&j);
    fm_json_mat(&j, "J_tcp", d->out[FM_J_TCP], 6, n);
    fm_json_nums(&j, "Jdqd_tcp", d->out[FM_JDQD_TCP], 6);
    fm_json_end_obj(&j);
    fm_json_done(&j);
}

//---- command ----

// parse, load, set the state, evaluate every quantity, print
int cmd_eval(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    const char *path = NULL;
    cli_state st = {0};
    int json = 0;
    cli_progress prog = {0};
    fm_progress pr = {cli_progress_print, &prog};
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, &pr};
    for (int i = 1; i < argc; i++) {
        const char *v;
        int r = cli_state_opt("eval", argc, argv, &i, &st);
        if (r < 0)
            return FM_BADINPUT;
        if (r > 0)
            continue;
        if (!strcmp(argv[i], "--json"))
            json = 1;
        else if ((r = cli_opt(argc, argv, &i, "--backend", &v)) != 0) {
            if (r < 0)
                return cli_usage_error("eval", "--backend needs a value");
            if (cli_backend("eval", v, &opts.backend))
                return FM_BADINPUT;
        } else if (argv[i][0] == '-' && argv[i][1])
            return cli_usage_error("eval", "unknown option '%s'", argv[i]);
        else if (path)
            return cli_usage_error("eval", "one model only ('%s', '%s')",
                                   path, argv[i]);
        else
            path = argv[i];
    }
    if (!path)
        return cli_usage_error("eval", "no model file given");

    fm_error err = {0};
    fm_topo t;
    memset(&t, 0, sizeof t);
    if (cli_read_topo(path, &t, &err))
        return cli_report(&err);
    int rc = FM_OK;
    fm_data *d = NULL;
    fm_model *m = fm_model_build(&t, &opts, NULL, &err);
    if (!m) {
        rc = cli_report(&err);
        goto done;
    }
    if (!(d = fm_data_new(m, &err))) {
        rc = cli_report(&err);
        goto done;
    }
    const char *pose;
    if ((rc = cli_state_apply("eval", &st, m, d, &pose)))
        goto done;
    for (int k = 0; k < FM_NQUANT; k++)
        fm_data_eval(m, d, st.rigid, k);
    if (json)
        print_json(m, st.rigid, d, pose);
    else
        print_text(m, st.rigid, d, pose);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "flexmill eval: cannot write the output\n");
        rc = FM_FAIL;
    }
done:
    fm_data_free(d);
    fm_model_free(m);
    fm_topo_free(&t);
    return rc;
}
