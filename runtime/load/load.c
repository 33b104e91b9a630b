/* load.c: topology -> generated code -> compiled fm_model */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "generator/emit.h"
#include "generator/topo.h"
#include "load/load.h"

/* statements per chunk under tcc: a chunk's frame holds about 8 bytes
 * per local, and this keeps it under 64 KB */
#ifndef TCC_MAX_STMTS
#define TCC_MAX_STMTS 5000
#endif

//---- source ----

// the text a compiler sees: the C file, its own header inlined
char *fm_code_source(const fm_code *c, fm_error *err)
{
    char inc[FM_NAME_MAX + 32];
    snprintf(inc, sizeof inc, "#include \"%s.h\"", c->prefix);
    const char *at = strstr(c->c_src, inc);
    size_t nc = strlen(c->c_src);
    size_t nh = at && c->h_src ? strlen(c->h_src) : 0;
    char *s = malloc(nc + nh + 2);
    if (!s) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return NULL;
    }
    if (!at || !c->h_src) {
        memcpy(s, c->c_src, nc + 1);
        return s;
    }
    // the header in place of its #include line, so line numbers of the
    // combined text are what the compiler reports
    size_t head = (size_t)(at - c->c_src);
    const char *rest = at + strlen(inc);
    memcpy(s, c->c_src, head);
    memcpy(s + head, c->h_src, nh);
    size_t n = head + nh;
    if (nh && c->h_src[nh - 1] != '\n' && *rest != '\n')
        s[n++] = '\n';
    memcpy(s + n, rest, strlen(rest) + 1);
    return s;
}

//---- model ----

void fm_model_free(fm_model *m)
{
    if (!m)
        return;
    for (int v = 0; v < 2; v++)
        fm_compiled_free(m->backend, m->code[v]);
    free(m->dof_name);
    free(m->dof_actuated);
    free(m->act_dof);
    free(m->dof_flex);
    free(m->q_lo);
    free(m->q_hi);
    free(m->qd_max);
    free(m->tau_max);
    free(m->param_name);
    free(m->param_default);
    free(m->pose_name);
    free(m->pose_q);
    free(m);
}

// linear search: models have tens of parameters, looked up at set-up
int fm_model_param(const fm_model *m, const char *name)
{
    for (int i = 0; i < m->nparam; i++)
        if (!strcmp(m->param_name[i], name))
            return i;
    return -1;
}

int fm_model_pose(const fm_model *m, const char *name)
{
    for (int i = 0; i < m->npose; i++)
        if (!strcmp(m->pose_name[i], name))
            return i;
    return -1;
}

int fm_model_nq(const fm_model *m, int rigid)
{
    return rigid ? m->nact : m->ndof;
}

int fm_model_dof(const fm_model *m, int rigid, int i)
{
    return rigid ? m->act_dof[i] : i;
}

// named poses, the TCP and gravity: what the simulation needs besides
// the kernels (after the DOFs, so that nact is known)
static int fill_frames(fm_model *m, const fm_topo *t, fm_error *err)
{
    m->npose = t->npose;
    int np = t->npose > 0 ? t->npose : 1, na = m->nact > 0 ? m->nact : 1;
    m->pose_name = calloc(np, sizeof *m->pose_name);
    m->pose_q = calloc((size_t)np * na, sizeof *m->pose_q);
    if (!m->pose_name || !m->pose_q) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    for (int i = 0; i < t->npose; i++) {
        snprintf(m->pose_name[i], FM_NAME_MAX, "%s", t->pose[i].name);
        if (m->nact > 0)
            memcpy(m->pose_q + (size_t)i * m->nact, t->pose[i].q,
                   m->nact * sizeof *m->pose_q);
    }
    if (t->tcp_body >= 0 && t->tcp_body < t->nbody)
        snprintf(m->tcp_body, FM_NAME_MAX, "%s", t->body[t->tcp_body].name);
    memcpy(m->tcp_xyz, t->tcp_xyz, sizeof m->tcp_xyz);
    memcpy(m->tcp_rpy, t->tcp_rpy, sizeof m->tcp_rpy);
    memcpy(m->gravity, t->gravity, sizeof m->gravity);
    return FM_OK;
}

// the joint limits of every DOF, infinite where there are none
static int fill_limits(fm_model *m, const fm_topo *t, fm_error *err)
{
    int n = m->ndof > 0 ? m->ndof : 1;
    m->q_lo = malloc(n * sizeof *m->q_lo);
    m->q_hi = malloc(n * sizeof *m->q_hi);
    m->qd_max = malloc(n * sizeof *m->qd_max);
    m->tau_max = malloc(n * sizeof *m->tau_max);
    if (!m->q_lo || !m->q_hi || !m->qd_max || !m->tau_max) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    for (int i = 0; i < n; i++) {
        m->q_lo[i] = -INFINITY;
        m->q_hi[i] = m->qd_max[i] = m->tau_max[i] = INFINITY;
    }
    for (int b = 0; b < t->nbody; b++) {
        const fm_body *y = &t->body[b];
        int i = fm_topo_dof_of_body(t, b);
        if (i < 0)
            continue;
        if (y->limits & FM_LIMIT_POS) {
            m->q_lo[i] = y->q_lo;
            m->q_hi[i] = y->q_hi;
        }
        if (y->limits & FM_LIMIT_VEL)
            m->qd_max[i] = y->qd_max;
        if (y->limits & FM_LIMIT_EFFORT)
            m->tau_max[i] = y->tau_max;
    }
    return FM_OK;
}

// names, DOF classes and parameters, from the topology
static int fill_meta(fm_model *m, const fm_topo *t, fm_error *err)
{
    snprintf(m->name, sizeof m->name, "%s", t->name);
    m->ndof = fm_topo_ndof(t);
    m->nparam = t->nparam;
    int n = m->ndof > 0 ? m->ndof : 1, np = m->nparam > 0 ? m->nparam : 1;
    m->dof_name = calloc(n, sizeof *m->dof_name);
    m->dof_actuated = calloc(n, sizeof *m->dof_actuated);
    m->act_dof = calloc(n, sizeof *m->act_dof);
    m->dof_flex = calloc(n, sizeof *m->dof_flex);
    m->param_name = calloc(np, sizeof *m->param_name);
    m->param_default = calloc(np, sizeof *m->param_default);
    if (!m->dof_name || !m->dof_actuated || !m->act_dof || !m->dof_flex ||
        !m->param_name || !m->param_default) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return FM_FAIL;
    }
    if (fill_limits(m, t, err))
        return FM_FAIL;
    for (int b = 0; b < t->nbody; b++) {
        int i = fm_topo_dof_of_body(t, b);
        if (i < 0)
            continue;
        snprintf(m->dof_name[i], FM_NAME_MAX, "%s", t->body[b].name);
        m->dof_actuated[i] = t->body[b].actuated;
        m->dof_flex[i] = t->body[b].actuated ? FM_FLEX_NONE : t->body[b].flex;
    }
    m->nact = 0;
    for (int i = 0; i < m->ndof; i++)
        if (m->dof_actuated[i])
            m->act_dof[m->nact++] = i;
    for (int i = 0; i < m->nparam; i++) {
        snprintf(m->param_name[i], FM_NAME_MAX, "%s", t->param[i].name);
        m->param_default[i] = t->param[i].value;
    }
    return FM_OK;
}

// PREFIX_name of compiled code into *k; FM_FAIL and err if it is missing
static int extra_kernel(const fm_load_opts *opts, void *code,
                        const char *prefix, const char *name, fm_kernel *k,
                        fm_error *err)
{
    char sym[FM_NAME_MAX + 32];
    snprintf(sym, sizeof sym, "%s_%s", prefix, name);
    if (!(*k = fm_compiled_kernel(opts->backend, code, sym))) {
        fm_error_set(err, FM_FAIL, "generated code has no function %s", sym);
        return FM_FAIL;
    }
    return FM_OK;
}

// generate one variant and compile it with the chosen backend
static int build_variant(fm_model *m, const fm_topo *t, int rigid,
                         const fm_load_opts *opts, fm_load_stats *st,
                         fm_error *err)
{
    fm_code code;
    memset(&code, 0, sizeof code);
    double t0 = fm_now();
    // tcc: M expanded entry by entry and chunks of up to TCC_MAX_STMTS
    // statements, which it runs in fewer instructions than small chunks
    // and loops; gcc keeps the defaults (it is superlinear on big chunks)
    int tcc = opts->backend == FM_BACKEND_TCC;
    fm_emit_opts eo = {tcc ? TCC_MAX_STMTS : 0, tcc};
    if (fm_generate(t, rigid, &eo, &code, err)) {
        fm_code_free(&code);
        return FM_FAIL;
    }
    double t1 = fm_now();
    fm_kernels *k = rigid ? &m->rigid : &m->flex;
    int want = rigid ? m->nact : m->ndof;
    int rc = FM_FAIL;
    char *src = NULL;
    if (code.ndof != want) {
        fm_error_set(err, FM_FAIL, "generated %s has %d DOFs, expected %d",
                     code.prefix, code.ndof, want);
        goto done;
    }
    if (!(src = fm_code_source(&code, err)))
        goto done;
    if (opts->backend == FM_BACKEND_CC)
        rc = fm_compile_cc(src, code.prefix, opts->cache_dir, opts->progress,
                           k->fn, &m->code[rigid], &st->cc_built[rigid],
                           st->cc_path[rigid], sizeof st->cc_path[rigid], err);
    else
        rc = fm_compile_tcc(src, code.prefix, k->fn, &m->code[rigid], err);
    if (rc)
        goto done;
    // the kernels beyond the quantities: all but forward are always there
    fm_kernel *xfn[FM_NEXTRA] = {&k->mass_h, &k->tcp_pose_J, &k->inverse,
                                 &k->forward};
    fm_ops *xops[FM_NEXTRA] = {&k->mass_h_ops, &k->tcp_pose_J_ops,
                               &k->inverse_ops, &k->forward_ops};
    for (int x = 0; x < FM_NEXTRA; x++) {
        *xfn[x] = NULL;
        *xops[x] = code.extra[x].ops;
        if ((code.extra[x].present || x != FM_X_FORWARD) &&
            extra_kernel(opts, m->code[rigid], code.prefix, fm_extra_name[x],
                         xfn[x], err)) {
            rc = FM_FAIL;
            goto done;
        }
    }
    k->ndof = code.ndof;
    k->nbody = code.nbody;
    k->nwork = code.nwork;
    memcpy(k->nout, code.nout, sizeof k->nout);
    memcpy(k->ops, code.ops, sizeof k->ops);
    st->gen_s[rigid] = t1 - t0;
    st->compile_s[rigid] = fm_now() - t1;
done:
    free(src);
    fm_code_free(&code);
    return rc;
}

// metadata, then the flexible and the rigid variant
fm_model *fm_model_build(const fm_topo *t, const fm_load_opts *opts,
                         fm_load_stats *stats, fm_error *err)
{
    fm_load_opts dflt = {FM_BACKEND_TCC, NULL, NULL};
    fm_load_stats scratch;
    if (!opts)
        opts = &dflt;
    if (!stats)
        stats = &scratch;
    memset(stats, 0, sizeof *stats);
    fm_model *m = calloc(1, sizeof *m);
    if (!m) {
        fm_error_set(err, FM_FAIL, "out of memory");
        return NULL;
    }
    m->backend = opts->backend;
    if (fill_meta(m, t, err) || fill_frames(m, t, err) ||
        build_variant(m, t, 0, opts, stats, err) ||
        build_variant(m, t, 1, opts, stats, err)) {
        fm_model_free(m);
        return NULL;
    }
    return m;
}

// read, then build; the topology is not kept
fm_model *fm_model_load(const char *yaml_path, const fm_load_opts *opts,
                        fm_error *err)
{
    fm_topo t;
    memset(&t, 0, sizeof t);
    if (fm_topo_read_yaml(yaml_path, &t, err))
        return NULL;
    fm_model *m = fm_model_build(&t, opts, NULL, err);
    fm_topo_free(&t);
    return m;
}
