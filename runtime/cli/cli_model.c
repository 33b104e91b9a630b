/* cli_model.c: model reading and state options shared by eval, inspect
 * and bench */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "cli/cli_model.h"

//---- options ----

// both spellings of an option with a value
int cli_opt(int argc, char **argv, int *i, const char *name, const char **val)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n))
        return 0;
    if (a[n] == '=') {
        *val = a + n + 1;
        return 1;
    }
    if (a[n])
        return 0;
    if (*i + 1 >= argc)
        return -1;
    *val = argv[++*i];
    return 1;
}

// the --backend names
int cli_backend(const char *cmd, const char *s, enum fm_backend *b)
{
    if (!strcmp(s, "tcc"))
        *b = FM_BACKEND_TCC;
    else if (!strcmp(s, "cc"))
        *b = FM_BACKEND_CC;
    else
        return cli_usage_error(cmd, "--backend must be tcc or cc, not '%s'",
                               s);
    return 0;
}

// YAML directly; URDF through the importer and a private temporary
int cli_read_topo(const char *path, fm_topo *t, fm_error *err)
{
    char shipped[1200];
    path = cli_shipped(path, "models", shipped, sizeof shipped);
    size_t n = strlen(path);
    if (n < 5 || strcmp(path + n - 5, ".urdf"))
        return fm_topo_read_yaml(path, t, err);
    // the importer writes YAML; read it back from a private directory
    char dir[] = "/tmp/flexmill-urdfXXXXXX", yaml[64];
    if (!mkdtemp(dir)) {
        fm_error_set(err, FM_FAIL, "cannot create a temporary directory");
        return FM_FAIL;
    }
    snprintf(yaml, sizeof yaml, "%s/model.yaml", dir);
    int rc = fm_urdf_import(path, NULL, NULL, yaml, err);
    if (rc == 0)
        rc = fm_topo_read_yaml(yaml, t, err);
    unlink(yaml);
    rmdir(dir);
    return rc;
}

//---- state ----

// --q, --qd, --pose, --param and --rigid
int cli_state_opt(const char *cmd, int argc, char **argv, int *i,
                  cli_state *s)
{
    static const char *const names[] = {"--q", "--qd", "--pose", "--param"};
    const char *v;
    for (int k = 0; k < 4; k++) {
        int r = cli_opt(argc, argv, i, names[k], &v);
        if (r < 0) {
            cli_usage_error(cmd, "%s needs a value", names[k]);
            return -1;
        }
        if (r == 0)
            continue;
        if (k == 0)
            s->q = v;
        else if (k == 1)
            s->qd = v;
        else if (k == 2)
            s->pose = v;
        else if (s->nparam < (int)(sizeof s->param / sizeof s->param[0]))
            s->param[s->nparam++] = v;
        else {
            cli_usage_error(cmd, "too many --param options");
            return -1;
        }
        return 1;
    }
    if (!strcmp(argv[*i], "--rigid")) {
        s->rigid = 1;
        return 1;
    }
    return 0;
}

// the comma-separated list of the variant's DOF names, for messages
static void dof_list(const fm_model *m, int rigid, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = 0;
    for (int i = 0; i < fm_model_nq(m, rigid) && len + 1 < size; i++) {
        int r = snprintf(buf + len, size - len, "%s%s", i ? "," : "",
                         m->dof_name[fm_model_dof(m, rigid, i)]);
        if (r < 0)
            break;
        len += (size_t)r;
    }
}

// a value list for the variant: n values in DOF order, or, on the flexible
// model, nact values for the actuated DOFs with the others zero
static int parse_vector(const char *cmd, const char *opt, const char *s,
                        const fm_model *m, int rigid, double *out)
{
    int n = fm_model_nq(m, rigid);
    double *v = calloc(n + 2, sizeof *v);
    if (!v)
        return cli_usage_error(cmd, "out of memory");
    int cnt = cli_parse_list(s, v, n + 1);
    int rc = 0;
    if (cnt == n) {
        memcpy(out, v, n * sizeof *v);
    } else if (!rigid && cnt == m->nact) {
        memset(out, 0, n * sizeof *out);
        for (int j = 0; j < m->nact; j++)
            out[m->act_dof[j]] = v[j];
    } else {
        char names[2048];
        dof_list(m, rigid, names, sizeof names);
        if (cnt < 0)
            rc = cli_usage_error(cmd, "%s '%s': expected %d comma-separated "
                                 "numbers (%s)", opt, s, n, names);
        else if (rigid || m->nact == n)
            rc = cli_usage_error(cmd, "%s has %d values, the %s model has %d "
                                 "DOFs (%s)", opt, cnt,
                                 rigid ? "rigid" : "flexible", n, names);
        else
            rc = cli_usage_error(cmd, "%s has %d values, the flexible model "
                                 "has %d DOFs (%s), %d of them actuated", opt,
                                 cnt, n, names, m->nact);
    }
    free(v);
    return rc;
}

// a named pose of the model into q (the variant's order; unactuated DOFs
// zero)
static int apply_pose(const char *cmd, const fm_model *m, int rigid,
                      const char *name, double *q)
{
    int i = fm_model_pose(m, name);
    if (i < 0) {
        char list[1024] = "";
        size_t len = 0;
        for (int k = 0; k < m->npose && len + 1 < sizeof list; k++) {
            int r = snprintf(list + len, sizeof list - len, "%s%s",
                             k ? ", " : "", m->pose_name[k]);
            if (r > 0)
                len += (size_t)r;
        }
        return cli_usage_error(cmd, "model %s has no pose '%s' (poses: %s)",
                               m->name, name, m->npose ? list : "none");
    }
    const double *pq = m->pose_q + (size_t)i * m->nact;
    memset(q, 0, fm_model_nq(m, rigid) * sizeof *q);
    for (int j = 0; j < m->nact; j++)
        q[rigid ? j : m->act_dof[j]] = pq[j];
    return 0;
}

// --param NAME=V
int cli_param_set(const fm_model *m, double *p, const char *s, fm_error *err)
{
    const char *eq = strchr(s, '=');
    char name[FM_NAME_MAX];
    if (!eq || eq == s || (size_t)(eq - s) >= sizeof name) {
        fm_error_set(err, FM_BADINPUT, "--param %s: want NAME=VALUE", s);
        return FM_BADINPUT;
    }
    memcpy(name, s, eq - s);
    name[eq - s] = 0;
    int k = fm_model_param(m, name);
    if (k < 0) {
        char list[2048] = "";
        size_t len = 0;
        for (int i = 0; i < m->nparam && len + 1 < sizeof list; i++) {
            int r = snprintf(list + len, sizeof list - len, "%s%s",
                             i ? ", " : "", m->param_name[i]);
            if (r > 0)
                len += (size_t)r;
        }
        fm_error_set(err, FM_BADINPUT, "--param: model %s has no parameter "
                     "'%s' (parameters: %s)", m->name, name,
                     m->nparam ? list : "none");
        return FM_BADINPUT;
    }
    double v;
    if (cli_parse_list(eq + 1, &v, 1) != 1) {
        fm_error_set(err, FM_BADINPUT, "--param %s: '%s' is not a number",
                     name, eq + 1);
        return FM_BADINPUT;
    }
    p[k] = v;
    return FM_OK;
}

// --param for eval and inspect: the message as a usage error
static int apply_param(const char *cmd, const char *s, const fm_model *m,
                       double *p)
{
    fm_error err = {0};
    if (cli_param_set(m, p, s, &err) != FM_OK)
        return cli_usage_error(cmd, "%s", err.msg);
    return 0;
}

// parameters first, then q (explicit, named pose, first pose), then qd
int cli_state_apply(const char *cmd, const cli_state *s, const fm_model *m,
                    fm_data *d, const char **pose_used)
{
    int n = fm_model_nq(m, s->rigid);
    double *q = s->rigid ? d->qr : d->q, *qd = s->rigid ? d->qdr : d->qd;
    *pose_used = NULL;
    memset(q, 0, n * sizeof *q);
    memset(qd, 0, n * sizeof *qd);
    for (int i = 0; i < s->nparam; i++)
        if (apply_param(cmd, s->param[i], m, d->p))
            return FM_BADINPUT;
    if (s->q && s->pose)
        return cli_usage_error(cmd, "give --q or --pose, not both");
    if (s->q) {
        if (parse_vector(cmd, "--q", s->q, m, s->rigid, q))
            return FM_BADINPUT;
    } else if (s->pose || m->npose > 0) {
        const char *name = s->pose ? s->pose : m->pose_name[0];
        if (apply_pose(cmd, m, s->rigid, name, q))
            return FM_BADINPUT;
        *pose_used = name;
    }
    if (s->qd && parse_vector(cmd, "--qd", s->qd, m, s->rigid, qd))
        return FM_BADINPUT;
    return 0;
}
