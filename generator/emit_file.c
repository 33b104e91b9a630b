/* emit_file.c: the generated files: one kernel per quantity (chunks and
 * the public function), the opening comment, the templates, fm_emit */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/ident.h"
#include "base/num.h"
#include "generator/emit.h"
#include "generator/emit_int.h"

//---- functions ----

static const char *const quantity_doc[FM_NQUANT] = {
    "M(q), ndof x ndof, row-major, symmetric",
    "h(q,qd): Coriolis, centrifugal and gyroscopic terms",
    "F_gravity(q) = -dV/dq",
    "F_spring(q,qd) = -(k q + d qd) on the unactuated DOFs",
    "TCP position p[3], then rotation R[9] row-major, base frame",
    "J_tcp(q), 6 x ndof row-major: rows vx vy vz wx wy wz, base frame",
    "Jdot(q,qd) qd at the TCP",
    "centre of mass of each body with mass, 3 x nbody",
};

static const char *const param_decl[5] = {
    "const double *restrict q", "const double *restrict qd",
    "const double *restrict p", "double *restrict out", "double *restrict w",
};
static const char *const param_name[5] = {"q", "qd", "p", "out", "w"};

// "(void)qd;" for each argument a body does not touch
static void put_unused(FILE *f, unsigned used)
{
    for (int i = 0; i < 5; i++)
        if (!(used & (1u << i)))
            fprintf(f, "    (void)%s;\n", param_name[i]);
}

// a chunk's name qdd for the accelerations (in w, where the inverse
// dynamics keeps what arrived in out)
static void put_qdd(FILE *f, const plan *p, unsigned used)
{
    if (used & USE_QDD)
        fprintf(f, "    const double *%s = w + %d;\n", p->in_name,
                p->qdd_w);
}

// the definition line of a kernel or one of its chunks
static void put_signature(FILE *f, const char *storage, const char *name)
{
    fprintf(f, "%s%s(\n    %s, %s,\n    %s, %s, %s)\n", storage, name,
            param_decl[0], param_decl[1], param_decl[2], param_decl[3],
            param_decl[4]);
}

typedef struct membuf {
    char *text;
    size_t len;
    FILE *f;
} membuf;

// a stream that writes into memory; NULL when out of memory
static FILE *mb_open(membuf *m)
{
    m->text = NULL;
    m->len = 0;
    m->f = open_memstream(&m->text, &m->len);
    return m->f;
}

// close the stream; the text stays (free it).  NULL, the text freed, if
// the stream never opened or ran out of memory on the way
static char *mb_close(membuf *m)
{
    if (!m->f)
        return NULL;
    int bad = ferror(m->f);
    bad |= fclose(m->f) != 0;
    m->f = NULL;
    if (bad) {
        free(m->text);
        m->text = NULL;
    }
    return m->text;
}

static int oom(fm_error *err, const char *what)
{
    fm_error_set(err, FM_FAIL, "emit: out of memory writing %s", what);
    return FM_FAIL;
}

typedef struct fn_stats {
    int nstmt, nchunk, nwork;
    fm_ops ops;
} fn_stats;

//---- M as a loop ----

// 1 if parent[] is the serial chain 0 <- 1 <- ... <- n-1
static int is_serial(const int *parent, int n)
{
    for (int i = 0; i < n; i++)
        if (parent[i] != i - 1)
            return 0;
    return 1;
}

// the loop M_ij = S_i . F_j over the ancestor pairs, S at w[base] and F at
// w[base + 6n] (the fm_dyn crb_* form), then the armatures; adds what it
// computes to ops
static void put_crb_loop(FILE *f, const fm_dyn *d, int base, fm_ops *ops)
{
    int n = d->ndof, serial = is_serial(d->crb_parent, n), npair = 0;
    for (int j = 0; j < n; j++)
        for (int i = j; i >= 0; i = d->crb_parent[i])
            npair++;
    fprintf(f, "    /* M_ij = M_ji = S_i . F_j for every ancestor i of j (i = j\n"
               "     * included)%s: S_i is the motion axis of DOF i, F_j the\n"
               "     * composite inertia of the subtree of j times S_j, both\n"
               "     * computed above.  A loop, because the %d products are all\n"
               "     * alike and expanded they would be most of the code fetched\n"
               "     * on every call. */\n",
            serial ? "" : ", 0 between DOFs on different branches", npair);
    fputs("    {\n", f);
    if (serial) {
        // the ancestors of j are 0..j: row j of the lower triangle is one
        // contiguous loop over i, 4 at a time so that gcc vectorizes it
        // (S is stored component-major for that); then M is mirrored
        fprintf(f, "        const double *S = w + %d; /* S[c*%d + i]: "
                   "component c of S_i */\n"
                   "        const double *F = w + %d; /* F[6*j + c] */\n",
                base, n, base + 6 * n);
        fprintf(f, "        for (int j = 0; j < %d; j++) {\n", n);
        fputs("            const double *g = F + 6 * j;\n", f);
        fprintf(f, "            double *row = out + %d * j;\n", n);
        fputs("            int i = 0;\n"
              "            for (; i + 4 <= j + 1; i += 4)\n"
              "                for (int k = i; k < i + 4; k++)\n", f);
        fprintf(f, "                    row[k] = (S[k] * g[0] + S[%d + k] * g[1] + "
                   "S[%d + k] * g[2]) +\n"
                   "                             (S[%d + k] * g[3] + S[%d + k] * g[4] + "
                   "S[%d + k] * g[5]);\n", n, 2 * n, 3 * n, 4 * n, 5 * n);
        fputs("            for (; i <= j; i++)\n", f);
        fprintf(f, "                row[i] = (S[i] * g[0] + S[%d + i] * g[1] + "
                   "S[%d + i] * g[2]) +\n"
                   "                         (S[%d + i] * g[3] + S[%d + i] * g[4] + "
                   "S[%d + i] * g[5]);\n", n, 2 * n, 3 * n, 4 * n, 5 * n);
        fputs("        }\n", f);
        fprintf(f, "        for (int j = 1; j < %d; j++) /* M is symmetric */\n"
                   "            for (int i = 0; i < j; i++)\n"
                   "                out[%d * i + j] = out[%d * j + i];\n"
                   "    }\n", n, n, n);
    } else {
        fputs("        static const int parent[] = {", f);
        for (int i = 0; i < n; i++)
            fprintf(f, "%s%s%d", i ? ", " : "",
                    i && i % 16 == 0 ? "\n            " : "", d->crb_parent[i]);
        fputs("};\n", f);
        fprintf(f, "        const double *S = w + %d; /* S[c*%d + i]: "
                   "component c of S_i */\n"
                   "        const double *F = w + %d; /* F[6*j + c] */\n",
                base, n, base + 6 * n);
        fprintf(f, "        for (int k = 0; k < %d; k++)\n"
                   "            out[k] = 0;\n", n * n);
        fprintf(f, "        for (int j = 0; j < %d; j++) {\n", n);
        fputs("            const double *g = F + 6 * j;\n"
              "            for (int i = j; i >= 0; i = parent[i]) {\n", f);
        fprintf(f, "                const double v = (S[i] * g[0] + S[%d + i] * g[1] + "
                   "S[%d + i] * g[2]) +\n"
                   "                                 (S[%d + i] * g[3] + S[%d + i] * g[4] + "
                   "S[%d + i] * g[5]);\n", n, 2 * n, 3 * n, 4 * n, 5 * n);
        fprintf(f, "                out[%d * i + j] = v;\n"
                   "                out[%d * j + i] = v;\n"
                   "            }\n"
                   "        }\n"
                   "    }\n", n, n);
    }
    ops->mul += 6L * npair;
    ops->add += 5L * npair;
    for (int j = 0; j < n; j++)
        if (d->crb_arm[j] != 0) {
            char buf[FM_FMT_DOUBLE_SIZE];
            fprintf(f, "    out[%d] += %s; /* armature */\n", j * n + j,
                    fm_fmt_double(buf, d->crb_arm[j]));
            ops->add++;
        }
}

const char *const fm_extra_name[FM_NEXTRA] = {"mass_h", "tcp_pose_J",
                                              "inverse", "forward"};

// the comment above each extra kernel's declaration in the header
static const char *const extra_doc[FM_NEXTRA] = {
    "/* M then h in one call, out = [M | h]: what they share is computed "
    "once */\n",
    "/* the TCP pose then J_tcp in one call, out = [tcp_pose | J_tcp] */\n",
    "/* the inverse dynamics M(q) qdd + h(q,qd) - F_gravity(q) by "
    "Newton-Euler:\n   qdd in out on entry, tau in out on return */\n",
    "/* the forward dynamics M(q)^-1 (tau - h(q,qd) + F_gravity(q)) by the\n"
    "   articulated-body algorithm: tau in out on entry, qdd in out on "
    "return */\n"};

// what one kernel computes: the expressions planned and where they go
typedef struct kspec {
    const char *name;   /* suffix of the function: "mass", "mass_h"      */
    const char *doc;
    int nentries;       /* entries of its result, for the comment        */
    const fm_ex *ex;    /* expressions planned as one function           */
    int nex;
    const int *map;     /* NULL, or the plan's out_map                   */
    int crb;            /* M's loop over S . F follows the chunks        */
    int nqdd;           /* > 0: the expressions read qdd[0..nqdd-1],
                           which arrive in out (the inverse dynamics)    */
    const char *in_name; /* with nqdd: the input's name (NULL: "qdd")    */
} kspec;

// the crb form's S and F as 12 * ndof expressions, DOF by DOF from the tip
// (S_j, F_j), so that values die soon; map[] stores S component-major for
// the loop, F after it: the layout put_crb_loop reads
static void crb_exprs(const fm_dyn *d, fm_ex *ex, int *map)
{
    int n = d->ndof;
    for (int j = n - 1, o = 0; j >= 0; j--) {
        for (int c = 0; c < 6; c++, o++) {
            ex[o] = d->crb_S[6 * j + c];
            map[o] = c * n + j;
        }
        for (int c = 0; c < 6; c++, o++) {
            ex[o] = d->crb_F[6 * j + c];
            map[o] = 6 * n + 6 * j + c;
        }
    }
}

// one kernel as C: chunks, then the public function
static int put_kernel(FILE *f, const fm_dyn *d, const kspec *ks,
                      const char *prefix, int max_stmts, fn_stats *st,
                      fm_error *err)
{
    // with the crb loop the chunks compute S and F into w, after the
    // chunks' own slots, and the loop forms the products
    int crb = ks->crb;
    plan *p = emit_plan_build(d->pool, ks->ex, ks->nex, max_stmts,
                              ks->nqdd > 0, ks->name, err);
    if (!p)
        return FM_FAIL;
    p->out_map = ks->map;
    if (ks->in_name)
        p->in_name = ks->in_name;
    if (crb)
        p->out_w = p->nwork;
    char name[FM_NAME_MAX + 48];
    snprintf(name, sizeof name, "%s_%s", prefix, ks->name);
    // bodies first: the op counts go into the comment above them
    membuf *body = emit_calloc(p->nchunk ? p->nchunk : 1, sizeof *body, err);
    unsigned *used = emit_calloc(p->nchunk ? p->nchunk : 1, sizeof *used,
                                 err);
    int nomem = !body || !used;
    for (int c = 0, j = 0; c < p->nchunk && !nomem; c++) {
        FILE *b = mb_open(&body[c]);
        if (!b) {
            nomem = 1;
            break;
        }
        p->used = 0;
        emit_chunk_begin(p, b, c, "    ");
        for (; j < p->ns && p->s[j].chunk == c; j++)
            emit_put_stmt(p, b, &p->s[j], "    ", NULL);
        used[c] = p->used;
        nomem = !mb_close(&body[c]);
    }
    membuf loop = {0};
    if (crb && !nomem && !p->bad) {
        FILE *lf = mb_open(&loop);
        if (lf)
            put_crb_loop(lf, d, p->out_w, &p->ops);
        nomem = !mb_close(&loop);
    }
    if (nomem || p->bad) {
        if (nomem)
            oom(err, name);
        else
            fm_error_set(err, FM_FAIL, "emit: %s has a non-finite constant "
                         "(a model value overflows)", name);
        for (int c = 0; body && c < p->nchunk; c++)
            free(body[c].text);
        free(body);
        free(used);
        free(loop.text);
        emit_plan_free(p);
        return FM_FAIL;
    }
    st->nstmt = p->ns;
    st->nchunk = p->nchunk;
    // chunks read qdd from w, one function from a local copy
    int qdd_in_w = ks->nqdd > 0 && p->nchunk > 1;
    st->nwork = crb ? p->out_w + 12 * d->ndof
                    : p->nwork + (qdd_in_w ? ks->nqdd : 0);
    st->ops = p->ops;

    fprintf(f, "\n//---- %s ----\n\n", ks->name);
    if (p->nchunk > 1) {
        for (int c = 0; c < p->nchunk; c++) {
            char cname[sizeof name + 16];
            snprintf(cname, sizeof cname, "%s_%d", name, c);
            fprintf(f, "// %s, part %d of %d\n", ks->name, c + 1, p->nchunk);
            put_signature(f, "FM_CHUNK void ", cname);
            fputs("{\n", f);
            put_unused(f, used[c] | (used[c] & USE_QDD ? USE_W : 0));
            put_qdd(f, p, used[c]);
            fputs(body[c].text, f);
            fputs("}\n\n", f);
        }
    }
    fprintf(f, "/* %s: %s.\n * %d entries, %d statements in %d chunk%s; "
               "%ld add, %ld mul, %ld div, %ld trig, %ld other */\n",
            ks->name, ks->doc, ks->nentries, p->ns,
            p->nchunk, p->nchunk == 1 ? "" : "s", p->ops.add, p->ops.mul,
            p->ops.div, p->ops.trig, p->ops.other);
    put_signature(f, "void ", name);
    fputs("{\n", f);
    // qdd arrives in out, which the statements overwrite as they go
    if (qdd_in_w)
        fprintf(f, "    for (int i = 0; i < %d; i++) /* %s, from out */\n"
                   "        w[%d + i] = out[i];\n", ks->nqdd, p->in_name,
                p->qdd_w);
    else if (ks->nqdd > 0)
        fprintf(f, "    double %s[%d];\n    for (int i = 0; i < %d; i++) "
                   "/* from out */\n        %s[i] = out[i];\n", p->in_name,
                ks->nqdd, ks->nqdd, p->in_name);
    if (p->nchunk > 1) {
        for (int c = 0; c < p->nchunk; c++)
            fprintf(f, "    %s_%d(q, qd, p, out, w);\n", name, c);
    } else {
        unsigned u = (p->nchunk ? used[0] : 0) |
                     (crb ? USE_OUT | USE_W : 0) |
                     (ks->nqdd > 0 ? USE_OUT : 0);
        put_unused(f, u);
        if (p->nchunk)
            fputs(body[0].text, f);
    }
    if (crb) {
        fputs(loop.text, f);
        free(loop.text);
    }
    fputs("}\n", f);
    for (int c = 0; c < p->nchunk; c++)
        free(body[c].text);
    free(body);
    free(used);
    emit_plan_free(p);
    return FM_OK;
}

// 1 if M is emitted as the crb loop (else entry by entry)
static int use_crb(const fm_dyn *d, int expanded)
{
    return d->crb_S && d->ndof > 0 && !expanded;
}

// quantity k of d as C
static int put_function(FILE *f, const fm_dyn *d, enum fm_quantity k,
                        const char *prefix, int max_stmts, int expanded,
                        fn_stats *st, fm_error *err)
{
    int crb = k == FM_MASS && use_crb(d, expanded);
    kspec ks = {fm_quantity_name[k], quantity_doc[k], d->nout[k], d->out[k],
                d->nout[k], NULL, crb, 0, NULL};
    fm_ex *ex = NULL;
    int *map = NULL;
    if (crb) {
        ex = emit_calloc(12 * d->ndof, sizeof *ex, err);
        map = emit_calloc(12 * d->ndof, sizeof *map, err);
        if (!ex || !map) {
            free(ex);
            free(map);
            return FM_FAIL;
        }
        crb_exprs(d, ex, map);
        ks.ex = ex;
        ks.nex = 12 * d->ndof;
        ks.map = map;
    }
    int rc = put_kernel(f, d, &ks, prefix, max_stmts, st, err);
    free(ex);
    free(map);
    return rc;
}

// M and h as one function, out = [M | h]: one plan over both, so that
// what they share (sin/cos, rotations, positions) is computed once
static int put_mass_h(FILE *f, const fm_dyn *d, const char *prefix,
                      int max_stmts, int expanded, fn_stats *st,
                      fm_error *err)
{
    int n = d->ndof, crb = use_crb(d, expanded);
    int nm = crb ? 12 * n : d->nout[FM_MASS], nh = d->nout[FM_H];
    fm_ex *ex = emit_calloc(nm + nh, sizeof *ex, err);
    int *map = emit_calloc(nm + nh, sizeof *map, err);
    if (!ex || !map) {
        free(ex);
        free(map);
        return FM_FAIL;
    }
    // M's expressions first (S and F into w as for M, or M's entries into
    // out), then h into out after M: measured faster under gcc than h
    // first (4.0 against 4.4 us on chain40)
    if (crb) {
        crb_exprs(d, ex, map);
    } else {
        if (nm) // a model without DOF has no arrays: memcpy(NULL) is UB
            memcpy(ex, d->out[FM_MASS], nm * sizeof *ex);
        for (int i = 0; i < nm; i++)
            map[i] = ~i;
    }
    if (nh)
        memcpy(ex + nm, d->out[FM_H], nh * sizeof *ex);
    for (int i = 0; i < nh; i++)
        map[nm + i] = ~(d->nout[FM_MASS] + i);
    kspec ks = {"mass_h", "M(q) then h(q,qd) in one call: out = [M "
                "(ndof x ndof, row-major) | h (ndof)]",
                d->nout[FM_MASS] + nh, ex, nm + nh, map, crb, 0, NULL};
    int rc = put_kernel(f, d, &ks, prefix, max_stmts, st, err);
    free(ex);
    free(map);
    return rc;
}

// the TCP pose then its Jacobian as one function, out = [pose | J]: they
// share every rotation and origin of the chain to the TCP
static int put_tcp_pose_J(FILE *f, const fm_dyn *d, const char *prefix,
                          int max_stmts, fn_stats *st, fm_error *err)
{
    int np = d->nout[FM_TCP_POSE], nj = d->nout[FM_J_TCP];
    fm_ex *ex = emit_calloc(np + nj + 1, sizeof *ex, err);
    if (!ex)
        return FM_FAIL;
    // a hand-made fm_dyn may lack either (memcpy(NULL) is UB)
    if (np)
        memcpy(ex, d->out[FM_TCP_POSE], np * sizeof *ex);
    if (nj)
        memcpy(ex + np, d->out[FM_J_TCP], nj * sizeof *ex);
    kspec ks = {"tcp_pose_J", "the TCP pose then its Jacobian in one call: "
                "out = [tcp_pose (12) | J_tcp (6 x ndof, row-major)]",
                np + nj, ex, np + nj, NULL, 0, 0, NULL};
    int rc = put_kernel(f, d, &ks, prefix, max_stmts, st, err);
    free(ex);
    return rc;
}

// the inverse dynamics, out = M qdd + h - F_gravity (qdd in out on entry)
static int put_inverse(FILE *f, const fm_dyn *d, const char *prefix,
                       int max_stmts, fn_stats *st, fm_error *err)
{
    if (!d->inv) // a hand-made fm_dyn without it (fm_dyn_build has it)
        return FM_OK;
    kspec ks = {"inverse", "the inverse dynamics M(q) qdd + h(q,qd) - "
                "F_gravity(q) by Newton-Euler; out holds qdd on entry",
                d->ndof, d->inv, d->ndof, NULL, 0, d->ndof, "qdd"};
    return put_kernel(f, d, &ks, prefix, max_stmts, st, err);
}

// the forward dynamics, out = M^-1 (tau - h + F_gravity) (tau in out on
// entry), where the model has it
static int put_forward(FILE *f, const fm_dyn *d, const char *prefix,
                       int max_stmts, fn_stats *st, fm_error *err)
{
    if (!d->fwd)
        return FM_OK;
    kspec ks = {"forward", "the forward dynamics M(q)^-1 (tau - h(q,qd) + "
                "F_gravity(q)) by the articulated-body algorithm; out holds "
                "tau on entry",
                d->ndof, d->fwd, d->ndof, NULL, 0, d->ndof, "tau"};
    return put_kernel(f, d, &ks, prefix, max_stmts, st, err);
}

//---- file header ----

static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

static const char *param_kind_name(enum fm_param_kind k)
{
    switch (k) {
    case FM_PARAM_STIFFNESS: return "stiffness";
    case FM_PARAM_DAMPING: return "damping";
    case FM_PARAM_MASS: return "mass";
    case FM_PARAM_JOINT_DAMPING: return "joint damping, not in the kernels";
    case FM_PARAM_FRICTION: return "joint friction, not in the kernels";
    default: return "other";
    }
}

// v in the fewest digits that read back exactly, or "-" when absent
static void limit_text(char *buf, size_t size, int has, double v)
{
    if (!has) {
        snprintf(buf, size, "-");
        return;
    }
    char num[FM_FMT_DOUBLE_SIZE];
    snprintf(buf, size, "%s", fm_fmt_double(num, v));
}

// the mimic joints: moving joints whose value follows a DOF's
static void put_mimics(FILE *f, const fm_topo *t)
{
    for (int b = 0; b < t->nbody; b++) {
        const fm_body *y = &t->body[b];
        if (!y->mimic || y->joint == FM_JOINT_FIXED)
            continue;
        fprintf(f, " *   mimic\t%-16s %-9s = %.10g q[%d] %s %.10g "
                   "(no DOF: follows %s)\n", y->name,
                y->joint == FM_JOINT_REVOLUTE ? "revolute" : "prismatic",
                y->mimic_mult, fm_topo_dof_of_body(t, y->mimic_of),
                y->mimic_off < 0 ? "-" : "+", fabs(y->mimic_off),
                t->body[y->mimic_of].name);
    }
}

// 1 if some DOF has a limit: then the header has the table and the arrays
static int has_limits(const fm_topo *t)
{
    for (int b = 0; t && b < t->nbody; b++)
        if (fm_body_is_dof(&t->body[b]) && t->body[b].limits)
            return 1;
    return 0;
}

// the joint limits as a table in the opening comment
static void put_limit_table(FILE *f, const fm_topo *t, const char *prefix)
{
    if (!has_limits(t))
        return;
    fprintf(f, " * joint limits (rad or m, rad/s or m/s, N.m or N; '-' none), "
               "also the arrays\n * %s_q_lo, _q_hi, _qd_max, _tau_max "
               "(-DBL_MAX or DBL_MAX where none):\n", prefix);
    fprintf(f, " *   %-6s %-16s %12s %12s %12s %12s\n", "", "", "lower",
            "upper", "velocity", "effort");
    for (int b = 0, i = 0; b < t->nbody; b++) {
        const fm_body *y = &t->body[b];
        if (!fm_body_is_dof(y))
            continue;
        char lo[32], hi[32], v[32], e[32], q[16];
        limit_text(lo, sizeof lo, y->limits & FM_LIMIT_POS, y->q_lo);
        limit_text(hi, sizeof hi, y->limits & FM_LIMIT_POS, y->q_hi);
        limit_text(v, sizeof v, y->limits & FM_LIMIT_VEL, y->qd_max);
        limit_text(e, sizeof e, y->limits & FM_LIMIT_EFFORT, y->tau_max);
        snprintf(q, sizeof q, "q[%d]", i++);
        fprintf(f, " *   %-6s %-16s %12s %12s %12s %12s\n", q, y->name, lo,
                hi, v, e);
    }
}

// the comment that opens both files: model, DOFs, parameters, op counts
static void put_header(FILE *f, const fm_topo *t, const fm_dyn *d,
                       const char *prefix, const char *file,
                       const fn_stats *st, const fm_code_extra *x,
                       int nwork)
{
    fprintf(f, "/* %s: dynamics of the robot model \"%s\", kernels %s_*\n",
            file, t ? t->name : prefix, prefix);
    fputs(" * generated by flexmill - do not edit", f);
    if (t && t->source[0])
        fprintf(f, "; regenerate with `flexmill gen %s`", base_name(t->source));
    fputs("\n *\n", f);
    if (t) {
        int nact = 0, ndof = 0;
        for (int b = 0; b < t->nbody; b++)
            if (fm_body_is_dof(&t->body[b])) {
                ndof++;
                nact += t->body[b].actuated;
            }
        fprintf(f, " * DOFs: %d in total, %d actuated, %d unactuated\n", ndof,
                nact, ndof - nact);
        for (int b = 0, i = 0; b < t->nbody; b++) {
            const fm_body *bd = &t->body[b];
            if (!fm_body_is_dof(bd))
                continue;
            fprintf(f, " *   q[%d]\t%-16s %-9s ", i++, bd->name,
                    bd->joint == FM_JOINT_REVOLUTE ? "revolute" : "prismatic");
            if (bd->actuated || bd->k_param < 0 || bd->k_param >= t->nparam)
                fputs("actuated\n", f);
            else
                fprintf(f, "spring k = p[%d] %s, d = p[%d] %s (%s)\n",
                        bd->k_param, t->param[bd->k_param].name, bd->d_param,
                        bd->d_param >= 0 && bd->d_param < t->nparam
                            ? t->param[bd->d_param].name : "-",
                        bd->flex == FM_FLEX_LINK ? "link" : "joint");
        }
        put_mimics(f, t);
        put_limit_table(f, t, prefix);
        fprintf(f, " * parameters p[], with their defaults:\n");
        for (int i = 0; i < t->nparam; i++)
            fprintf(f, " *   p[%d]\t%-16s = %.10g (%s)\n", i, t->param[i].name,
                    t->param[i].value, param_kind_name(t->param[i].kind));
        if (t->nparam == 0)
            fputs(" *   (none)\n", f);
    } else {
        fprintf(f, " * DOFs: %d\n", d->ndof);
    }
    fprintf(f, " * bodies with mass: %d; work array: %d doubles\n *\n", d->nbody,
            nwork);
    fprintf(f, " * %-10s %7s %6s %6s %7s %7s %5s %5s %5s\n", "function",
            "entries", "stmts", "chunks", "add", "mul", "div", "trig", "other");
    for (int k = 0; k < FM_NQUANT; k++)
        fprintf(f, " * %-10s %7d %6d %6d %7ld %7ld %5ld %5ld %5ld\n",
                fm_quantity_name[k], d->nout[k], st[k].nstmt, st[k].nchunk,
                st[k].ops.add, st[k].ops.mul, st[k].ops.div, st[k].ops.trig,
                st[k].ops.other);
    for (int k = 0; k < FM_NEXTRA; k++)
        if (x[k].present)
            fprintf(f, " * %-10s %7d %6d %6d %7ld %7ld %5ld %5ld %5ld\n",
                    fm_extra_name[k], x[k].nout, x[k].nstmt, x[k].nchunk,
                    x[k].ops.add, x[k].ops.mul, x[k].ops.div, x[k].ops.trig,
                    x[k].ops.other);
    fputs(" */", f);
}

//---- templates ----

const char *fm_template_find(const char *name); /* embedded by the build */

// tmpl with each @KEY@ replaced by its value; an unknown key is an error
static int expand(FILE *f, const char *tname, const char *const (*kv)[2],
                  int nkv, fm_error *err)
{
    const char *s = fm_template_find(tname);
    if (!s) {
        fm_error_set(err, FM_FAIL, "emit: template %s is missing", tname);
        return FM_FAIL;
    }
    while (*s) {
        const char *at = strchr(s, '@');
        if (!at) {
            fputs(s, f);
            break;
        }
        fwrite(s, 1, at - s, f);
        const char *end = strchr(at + 1, '@');
        int i = 0;
        for (; end && i < nkv; i++)
            if ((size_t)(end - at - 1) == strlen(kv[i][0]) &&
                !strncmp(at + 1, kv[i][0], end - at - 1))
                break;
        if (!end || i == nkv) {
            fm_error_set(err, FM_FAIL, "emit: template %s: unknown "
                         "placeholder near \"%.20s\"", tname, at);
            return FM_FAIL;
        }
        fputs(kv[i][1], f);
        s = end + 1;
    }
    return FM_OK;
}

//---- model data ----

/* A program that links the generated code statically needs what the model
 * file said beside the kernels: the parameters' defaults and names, the
 * DOF names and which DOFs are actuated.  Arrays in the .c, declared in
 * the .h; a zero-length array is not C, so an empty one gets one unused
 * entry (the sizes are the _NPARAM and _NDOF macros). */

// the body of DOF i, or NULL without a topology
static const fm_body *dof_body(const fm_topo *t, int i)
{
    for (int b = 0; t && b < t->nbody; b++)
        if (fm_topo_dof_of_body(t, b) == i)
            return &t->body[b];
    return NULL;
}

// actuated DOFs of the variant
static int count_actuated(const fm_topo *t, const fm_dyn *d)
{
    int n = 0;
    for (int i = 0; i < d->ndof; i++) {
        const fm_body *b = dof_body(t, i);
        n += !b || b->actuated;
    }
    return n;
}

// the declarations, for the .h
static void put_data_decls(FILE *f, const char *prefix)
{
    fprintf(f, "/* the model's data, for programs that link this code: "
               "parameter defaults\n * (the model file's values) and "
               "names, %s_NPARAM each; DOF names and\n * 1 (actuated) or 0 "
               "(unactuated: a spring and a damper), %s_NDOF each */\n",
            prefix, prefix);
    fprintf(f, "extern const double %s_param_default[];\n"
               "extern const char *const %s_param_name[];\n"
               "extern const char *const %s_dof_name[];\n"
               "extern const int %s_dof_actuated[];\n",
            prefix, prefix, prefix, prefix);
}

// the definitions, for the .c
static void put_data(FILE *f, const fm_topo *t, const fm_dyn *d,
                     const char *prefix)
{
    int np = t ? t->nparam : 0, nd = d->ndof;
    fputs("\n//---- model data (declared in the header) ----\n\n", f);
    fprintf(f, "const double %s_param_default[%d] = {", prefix, np ? np : 1);
    for (int i = 0; i < np; i++) {
        char buf[FM_FMT_DOUBLE_SIZE];
        fprintf(f, "%s\n    %s /* %s */", i ? "," : "",
                fm_fmt_double(buf, t->param[i].value), t->param[i].name);
    }
    fputs(np ? "\n};\n" : "0 /* no parameters */};\n", f);
    fprintf(f, "const char *const %s_param_name[%d] = {", prefix, np ? np : 1);
    for (int i = 0; i < np; i++)
        fprintf(f, "%s\"%s\"", i ? ", " : "", t->param[i].name);
    fputs(np ? "};\n" : "\"\" /* no parameters */};\n", f);
    fprintf(f, "const char *const %s_dof_name[%d] = {", prefix, nd ? nd : 1);
    for (int i = 0; i < nd; i++) {
        const fm_body *b = dof_body(t, i);
        fprintf(f, "%s\"", i ? ", " : "");
        if (b)
            fputs(b->name, f);
        else
            fprintf(f, "q%d", i);
        fputc('"', f);
    }
    fputs(nd ? "};\n" : "\"\" /* no DOF */};\n", f);
    fprintf(f, "const int %s_dof_actuated[%d] = {", prefix, nd ? nd : 1);
    for (int i = 0; i < nd; i++) {
        const fm_body *b = dof_body(t, i);
        fprintf(f, "%s%d", i ? ", " : "", !b || b->actuated);
    }
    fputs(nd ? "};\n" : "0 /* no DOF */};\n", f);
}

// the limit arrays' declarations, for the .h (models with limits)
static void put_limit_decls(FILE *f, const fm_topo *t, const char *prefix)
{
    if (!has_limits(t))
        return;
    fprintf(f, "/* joint limits of each DOF, %s_NDOF each (the table above): "
               "position\n * lower and upper, velocity and effort; -DBL_MAX "
               "or DBL_MAX where\n * there is none */\n", prefix);
    fprintf(f, "extern const double %s_q_lo[], %s_q_hi[], %s_qd_max[], "
               "%s_tau_max[];\n", prefix, prefix, prefix, prefix);
}

// one limit array: field k of every DOF (0 lower, 1 upper, 2 velocity,
// 3 effort)
static void put_limit_array(FILE *f, const fm_topo *t, const fm_dyn *d,
                            const char *prefix, int k)
{
    static const char *const name[4] = {"q_lo", "q_hi", "qd_max", "tau_max"};
    static const unsigned bit[4] = {FM_LIMIT_POS, FM_LIMIT_POS, FM_LIMIT_VEL,
                                    FM_LIMIT_EFFORT};
    fprintf(f, "const double %s_%s[%d] = {", prefix, name[k],
            d->ndof ? d->ndof : 1);
    for (int i = 0; i < d->ndof; i++) {
        const fm_body *y = dof_body(t, i);
        const double v[4] = {y->q_lo, y->q_hi, y->qd_max, y->tau_max};
        char buf[40];
        if (y->limits & bit[k])
            limit_text(buf, sizeof buf, 1, v[k]);
        else
            snprintf(buf, sizeof buf, "%s", k == 0 ? "-DBL_MAX" : "DBL_MAX");
        fprintf(f, "%s%s", i ? ", " : "", buf);
    }
    fputs("};\n", f);
}

// the limit arrays, for the .c (models with limits)
static void put_limits(FILE *f, const fm_topo *t, const fm_dyn *d,
                       const char *prefix)
{
    if (!has_limits(t))
        return;
    // no infinity: tcc cannot initialise with one, nor include <float.h>
    fputs("\n/* joint limits; DBL_MAX: none */\n#ifndef DBL_MAX\n"
          "#define DBL_MAX 1.7976931348623157e308\n#endif\n", f);
    for (int k = 0; k < 4; k++)
        put_limit_array(f, t, d, prefix, k);
}

//---- entry points ----

// release the sources of generated code
void fm_code_free(fm_code *c)
{
    if (!c)
        return;
    free(c->c_src);
    free(c->h_src);
    c->c_src = c->h_src = NULL;
}

// every name that reaches the generated text must be a plain identifier
static int check_names(const fm_topo *t, const char *prefix, fm_error *err)
{
    if (!fm_ident_ok(prefix) || strlen(prefix) >= FM_NAME_MAX + 8) {
        fm_error_set(err, FM_FAIL, "emit: '%s' is not a valid C prefix", prefix);
        return FM_FAIL;
    }
    if (!t)
        return FM_OK;
    for (int b = 0; b < t->nbody; b++)
        if (!fm_ident_ok(t->body[b].name)) {
            fm_error_set(err, FM_FAIL, "emit: body name '%s' is not a valid "
                         "identifier", t->body[b].name);
            return FM_FAIL;
        }
    for (int i = 0; i < t->nparam; i++)
        if (!fm_ident_ok(t->param[i].name)) {
            fm_error_set(err, FM_FAIL, "emit: parameter name '%s' is not a "
                         "valid identifier", t->param[i].name);
            return FM_FAIL;
        }
    return FM_OK;
}

// the .c and .h text of all kernels of one model variant; M as a loop
// where d has the form for it, unless opts->expanded
static int emit_code(const fm_topo *t, const fm_dyn *d, const char *prefix,
                     const fm_emit_opts *opts, fm_code *out, fm_error *err)
{
    memset(out, 0, sizeof *out);
    if (check_names(t, prefix, err))
        return FM_FAIL;
    if (fm_ex_pool_error(d->pool)) {
        fm_error_set(err, FM_FAIL, "emit: %s", fm_ex_pool_error(d->pool));
        return FM_FAIL;
    }
    int max_stmts = opts && opts->max_stmts > 0 ? opts->max_stmts : 200;
    int expanded = opts && opts->expanded;
    snprintf(out->prefix, sizeof out->prefix, "%s", prefix);
    out->ndof = d->ndof;
    out->nbody = d->nbody;

    fn_stats st[FM_NQUANT];
    memset(st, 0, sizeof st);
    membuf body;
    FILE *bf = mb_open(&body);
    if (!bf)
        return oom(err, prefix);
    for (int k = 0; k < FM_NQUANT; k++)
        if (put_function(bf, d, k, prefix, max_stmts,
                         expanded, &st[k], err)) {
            free(mb_close(&body));
            return FM_FAIL;
        }
    // the kernels beyond the quantities (enum fm_extra's order)
    fn_stats xs[FM_NEXTRA];
    memset(xs, 0, sizeof xs);
    if (put_mass_h(bf, d, prefix, max_stmts, expanded, &xs[FM_X_MASS_H],
                   err) ||
        put_tcp_pose_J(bf, d, prefix, max_stmts, &xs[FM_X_TCP_POSE_J], err) ||
        put_inverse(bf, d, prefix, max_stmts, &xs[FM_X_INVERSE], err) ||
        put_forward(bf, d, prefix, max_stmts, &xs[FM_X_FORWARD], err)) {
        free(mb_close(&body));
        return FM_FAIL;
    }
    if (!mb_close(&body))
        return oom(err, prefix);
    int n = d->ndof;
    int xout[FM_NEXTRA] = {d->nout[FM_MASS] + d->nout[FM_H],
                           d->nout[FM_TCP_POSE] + d->nout[FM_J_TCP], n, n};
    int xhas[FM_NEXTRA] = {1, 1, d->inv != NULL, d->fwd != NULL};
    for (int k = 0; k < FM_NEXTRA; k++) {
        fm_code_extra *x = &out->extra[k];
        x->present = xhas[k];
        x->nout = xout[k];
        x->nstmt = xs[k].nstmt;
        x->nchunk = xs[k].nchunk;
        x->ops = xs[k].ops;
        if (xs[k].nwork > out->nwork)
            out->nwork = xs[k].nwork;
    }
    for (int k = 0; k < FM_NQUANT; k++) {
        out->nout[k] = d->nout[k];
        out->ops[k] = st[k].ops;
        out->nstmt[k] = st[k].nstmt;
        out->nchunk[k] = st[k].nchunk;
        if (st[k].nwork > out->nwork)
            out->nwork = st[k].nwork;
    }

    // the header: sizes, parameter indices, declarations
    membuf defs = {0}, decls = {0}, hc = {0}, hh = {0}, c = {0}, h = {0};
    FILE *f = mb_open(&defs);
    if (f) {
        fprintf(f, "#define %s_NDOF %d\n#define %s_NBODY %d\n"
                   "#define %s_NWORK %d\n#define %s_NPARAM %d\n", prefix,
                d->ndof, prefix, d->nbody, prefix, out->nwork, prefix,
                t ? t->nparam : 0);
        fprintf(f, "#define %s_NACT %d\n", prefix, count_actuated(t, d));
        for (int k = 0; k < FM_NQUANT; k++)
            fprintf(f, "#define %s_NOUT_%s %d\n", prefix, fm_quantity_name[k],
                    d->nout[k]);
        for (int k = 0; k < FM_NEXTRA; k++)
            if (out->extra[k].present)
                fprintf(f, "#define %s_NOUT_%s %d\n", prefix,
                        fm_extra_name[k], out->extra[k].nout);
        for (int i = 0; t && i < t->nparam; i++)
            fprintf(f, "#define %s_P_%s %d\n", prefix, t->param[i].name, i);
    }
    int rc = mb_close(&defs) ? FM_OK : oom(err, prefix);
    if (!rc && (f = mb_open(&decls))) {
        for (int k = 0; k < FM_NQUANT; k++)
            fprintf(f, "/* %s */\nvoid %s_%s(const double *q, const double "
                       "*qd, const double *p,\n    double *out, double *w);\n",
                    quantity_doc[k], prefix, fm_quantity_name[k]);
        for (int k = 0; k < FM_NEXTRA; k++)
            if (out->extra[k].present)
                fprintf(f, "%svoid %s_%s(const double *q, const double *qd, "
                           "const double *p,\n    double *out, double *w);\n",
                        extra_doc[k], prefix, fm_extra_name[k]);
        put_data_decls(f, prefix);
        put_limit_decls(f, t, prefix);
    }
    if (!rc && !mb_close(&decls))
        rc = oom(err, prefix);
    membuf data = {0};
    if (!rc && (f = mb_open(&data))) {
        put_data(f, t, d, prefix);
        put_limits(f, t, d, prefix);
    }
    if (!rc && !mb_close(&data))
        rc = oom(err, prefix);
    char cname[FM_NAME_MAX + 16], hname[FM_NAME_MAX + 16], guard[FM_NAME_MAX + 16];
    snprintf(cname, sizeof cname, "%s.c", prefix);
    snprintf(hname, sizeof hname, "%s.h", prefix);
    snprintf(guard, sizeof guard, "%s_H", prefix);
    for (char *g = guard; *g; g++)
        if (*g >= 'a' && *g <= 'z')
            *g -= 32;
    if (!rc && (f = mb_open(&hc)))
        put_header(f, t, d, prefix, cname, st, out->extra, out->nwork);
    if (!rc && !mb_close(&hc))
        rc = oom(err, prefix);
    if (!rc && (f = mb_open(&hh)))
        put_header(f, t, d, prefix, hname, st, out->extra, out->nwork);
    if (!rc && !mb_close(&hh))
        rc = oom(err, prefix);

    const char *const ckv[][2] = {
        {"HEADER", hc.text}, {"PREFIX", prefix}, {"DATA", data.text},
        {"BODY", body.text}};
    const char *const hkv[][2] = {
        {"HEADER", hh.text}, {"PREFIX", prefix}, {"GUARD", guard},
        {"DEFINES", defs.text}, {"DECLS", decls.text}};
    if (!rc) {
        rc = (f = mb_open(&c)) ? expand(f, "model.c.in", ckv,
                                              (int)(sizeof ckv / sizeof *ckv), err)
                               : oom(err, cname);
        if (!mb_close(&c) && !rc)
            rc = oom(err, cname);
    }
    if (!rc) {
        rc = (f = mb_open(&h)) ? expand(f, "model.h.in", hkv, 5, err)
                               : oom(err, hname);
        if (!mb_close(&h) && !rc)
            rc = oom(err, hname);
    }
    free(body.text);
    free(defs.text);
    free(decls.text);
    free(data.text);
    free(hc.text);
    free(hh.text);
    out->c_src = c.text;
    out->h_src = h.text;
    if (rc) {
        fm_code_free(out);
        return FM_FAIL;
    }
    return FM_OK;
}

// emit_code with every number in C syntax, whatever the program's locale
int fm_emit(const fm_topo *t, const fm_dyn *d, const char *prefix,
            const fm_emit_opts *opts, fm_code *out, fm_error *err)
{
    locale_t loc = fm_locale_c();
    int rc = emit_code(t, d, prefix, opts, out, err);
    fm_locale_restore(loc);
    return rc;
}
