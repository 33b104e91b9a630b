/* traj.c: Hermite nodes on R^3 x SO(3) (traj.h, docs/trajectory.md).
 *
 * Invariants:
 *  - node times strictly increase; every R and frame is a rotation to 1e-9;
 *  - seg[i] is always derived from node[i] and node[i+1]: every function
 *    that changes a node recomputes the one or two segments beside it, so
 *    that sampling only evaluates polynomials, one exp and a few crosses;
 *  - fm_traj_sample writes nothing but its output: a trajectory is shared
 *    read-only by the threads that simulate it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "base/out.h"
#include "base/se3.h"
#include "traj/traj.h"

#define ROT_TOL 1e-9      // |R R^T - I| accepted for a rotation
#define MAX_NODES 10000000

// file units: value in the file = SI value * scale.  long double so that
// the conversion is exact enough to read back the same double (put_num)
#define PI_L 3.141592653589793238462643383279502884L
#define TO_MM 1000.0L
#define TO_DEG (180.0L / PI_L)

// the code of the error just reported (the first one wins, so err may
// hold an earlier error: its code is returned, still nonzero)
static int failed(const fm_error *err)
{
    return err && err->code ? err->code : FM_FAIL;
}

// every one of x[0..n-1] is finite
static int finite_n(const double *x, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

// why nd cannot be a node, or NULL; time order is the caller's business
static const char *node_bad(const fm_traj_node *nd)
{
    if (!isfinite(nd->t) || !finite_n(nd->p, 3) || !finite_n(nd->R, 9) ||
        !finite_n(nd->v, 3) || !finite_n(nd->w, 3))
        return "a value is not finite";
    if (!(fm_so3_ortho_err(nd->R) <= ROT_TOL))
        return "R is not a rotation (orthonormal within 1e-9, det +1)";
    if (nd->has_frame && !(fm_so3_ortho_err(nd->frame) <= ROT_TOL))
        return "its frame is not a rotation (orthonormal within 1e-9)";
    return NULL;
}

//---- segments ----

// seg[i] from node[i] and node[i+1]: the frame, the rotation vectors of
// both ends in it, and the tangents d phi/ds = h J_r^-1(phi) R^T w, which
// make the body rate J_r(phi) phid equal the node's R^T w at both ends
static void seg_update(fm_traj *tr, int i)
{
    const fm_traj_node *a = &tr->node[i], *b = &tr->node[i + 1];
    fm_traj_seg *s = &tr->seg[i];
    double M[9], phi1[3], wb[3], Ji[9];
    s->h = b->t - a->t;
    memcpy(s->F, a->has_frame ? a->frame : a->R, sizeof s->F);
    if (a->has_frame) {
        fm_so3_tmul(s->F, a->R, M);
        fm_so3_log(M, s->phi0);
    } else {
        memset(s->phi0, 0, sizeof s->phi0); // exact: it starts at R_i
    }
    fm_so3_tmul(s->F, b->R, M);
    fm_so3_log(M, phi1);
    for (int k = 0; k < 3; k++)
        s->dphi[k] = phi1[k] - s->phi0[k];
    fm_so3_tapply(a->R, a->w, wb);
    fm_so3_jr_inv(s->phi0, Ji);
    fm_so3_apply(Ji, wb, s->m0);
    fm_so3_tapply(b->R, b->w, wb);
    fm_so3_jr_inv(phi1, Ji);
    fm_so3_apply(Ji, wb, s->m1);
    for (int k = 0; k < 3; k++) {
        s->m0[k] *= s->h;
        s->m1[k] *= s->h;
    }
}

//---- storage ----

// release the arrays; tr is empty again
void fm_traj_free(fm_traj *tr)
{
    free(tr->node);
    free(tr->seg);
    memset(tr, 0, sizeof *tr);
}

// room for one more node (and its segment)
static int grow(fm_traj *tr, fm_error *err)
{
    if (tr->n < tr->cap)
        return 0;
    int cap = tr->cap ? 2 * tr->cap : 16;
    if (cap > MAX_NODES) {
        fm_error_set(err, FM_BADINPUT, "trajectory longer than 10^7 nodes");
        return -1;
    }
    fm_traj_node *nd = realloc(tr->node, sizeof *nd * (size_t)cap);
    if (nd)
        tr->node = nd;
    fm_traj_seg *sg = realloc(tr->seg, sizeof *sg * (size_t)cap);
    if (sg)
        tr->seg = sg;
    if (!nd || !sg) {
        fm_error_set(err, FM_FAIL, "out of memory for %d trajectory nodes",
                     cap);
        return -1;
    }
    tr->cap = cap;
    return 0;
}

// dst = tr, freeing what dst held: the last step of every builder, so
// that a failure leaves dst untouched
static void replace(fm_traj *dst, fm_traj *tr)
{
    fm_traj_free(dst);
    *dst = *tr;
}

// a deep copy (nodes and their derived segments)
int fm_traj_copy(fm_traj *dst, const fm_traj *src, fm_error *err)
{
    if (dst == src)
        return FM_OK;
    fm_traj tr = {0};
    int cap = src->n > 0 ? src->n : 1;
    tr.node = malloc(sizeof *tr.node * (size_t)cap);
    tr.seg = malloc(sizeof *tr.seg * (size_t)cap);
    if (!tr.node || !tr.seg) {
        fm_traj_free(&tr);
        fm_error_set(err, FM_FAIL, "out of memory copying a trajectory");
        return failed(err);
    }
    tr.n = src->n;
    tr.cap = cap;
    if (src->n > 0) {
        memcpy(tr.node, src->node, sizeof *tr.node * (size_t)src->n);
        memcpy(tr.seg, src->seg, sizeof *tr.seg * (size_t)(src->n - 1));
    }
    replace(dst, &tr);
    return FM_OK;
}

// append after the last node, checked, and derive the new segment
int fm_traj_add_node(fm_traj *tr, const fm_traj_node *nd, fm_error *err)
{
    const char *why = node_bad(nd);
    if (why) {
        fm_error_set(err, FM_BADINPUT, "node %d: %s", tr->n, why);
        return failed(err);
    }
    if (tr->n > 0 && !(nd->t > tr->node[tr->n - 1].t)) {
        fm_error_set(err, FM_BADINPUT, "node %d: time %.17g s is not after "
                     "the previous node's %.17g s", tr->n, nd->t,
                     tr->node[tr->n - 1].t);
        return failed(err);
    }
    if (grow(tr, err))
        return failed(err);
    tr->node[tr->n++] = *nd;
    if (tr->n >= 2)
        seg_update(tr, tr->n - 2);
    return FM_OK;
}

// replace node i, checked, and rederive its two segments
int fm_traj_set_node(fm_traj *tr, int i, const fm_traj_node *nd,
                     fm_error *err)
{
    if (i < 0 || i >= tr->n) {
        fm_error_set(err, FM_BADINPUT, "node %d does not exist (%d nodes)",
                     i, tr->n);
        return failed(err);
    }
    const char *why = node_bad(nd);
    if (why) {
        fm_error_set(err, FM_BADINPUT, "node %d: %s", i, why);
        return failed(err);
    }
    if ((i > 0 && !(nd->t > tr->node[i - 1].t)) ||
        (i + 1 < tr->n && !(nd->t < tr->node[i + 1].t))) {
        fm_error_set(err, FM_BADINPUT, "node %d: time %.17g s is not "
                     "between its neighbours'", i, nd->t);
        return failed(err);
    }
    tr->node[i] = *nd;
    if (i > 0)
        seg_update(tr, i - 1);
    if (i + 1 < tr->n)
        seg_update(tr, i);
    return FM_OK;
}

// at least one segment to sample
int fm_traj_check(const fm_traj *tr, fm_error *err)
{
    if (tr->n < 2) {
        fm_error_set(err, FM_BADINPUT, "a trajectory needs at least 2 "
                     "nodes, it has %d", tr->n);
        return failed(err);
    }
    return FM_OK;
}

//---- sampling ----

// the cubic Hermite basis on [0, 1] in the form x0 + b0 dx + b1 m0 + b2 m1
// (dx = x1 - x0, m = tangents over s), and its first two derivatives
typedef struct herm {
    double b[3], d[3], dd[3];
} herm;

// the basis and its derivatives over s
static void herm_at(double s, herm *H)
{
    double s2 = s * s, u = 1 - s;
    H->b[0] = s2 * (3 - 2 * s);
    H->b[1] = s * u * u;
    H->b[2] = s2 * (s - 1);
    H->d[0] = 6 * s * u;
    H->d[1] = u * (1 - 3 * s);
    H->d[2] = s * (3 * s - 2);
    H->dd[0] = 6 - 12 * s;
    H->dd[1] = 6 * s - 4;
    H->dd[2] = 6 * s - 2;
}

// a cubic and its derivatives over t (ih = 1 / h) from its Hermite data
static void herm_eval(const herm *H, double ih, const double x0[3],
                      const double dx[3], const double m0[3],
                      const double m1[3], double x[3], double xd[3],
                      double xdd[3])
{
    for (int k = 0; k < 3; k++) {
        x[k] = x0[k] + H->b[0] * dx[k] + H->b[1] * m0[k] + H->b[2] * m1[k];
        xd[k] = ih * (H->d[0] * dx[k] + H->d[1] * m0[k] + H->d[2] * m1[k]);
        xdd[k] = ih * ih *
                 (H->dd[0] * dx[k] + H->dd[1] * m0[k] + H->dd[2] * m1[k]);
    }
}

// the segment i with t_i <= t <= t_i+1, for t inside the node times.
// Bisection whose step is a conditional move, not a branch: the
// comparisons are unpredictable, and mispredictions dominated sampling.
static int find_seg(const fm_traj *tr, double t)
{
    int lo = 0, len = tr->n - 1; // segments lo .. lo + len - 1
    while (len > 1) {
        int half = len / 2;
        lo = tr->node[lo + half].t <= t ? lo + half : lo;
        len -= half;
    }
    return lo;
}

// outside the node times: at rest at the end node
static void hold(const fm_traj *tr, double t, fm_traj_pt *o)
{
    memset(o, 0, sizeof *o);
    if (tr->n == 0) {
        fm_so3_eye(o->R);
        o->seg = -1;
        return;
    }
    int before = !(t >= tr->node[0].t); // NaN too: a defined answer
    const fm_traj_node *nd = &tr->node[before ? 0 : tr->n - 1];
    memcpy(o->p, nd->p, sizeof o->p);
    memcpy(o->R, nd->R, sizeof o->R);
    o->seg = before ? -1 : tr->n - 1;
}

// R = F exp(phi), w = R J_r phid, wd = R d/dt(J_r phid): the angular
// acceleration has no R-derivative term because d/dt(R wb) = R (wb x wb
// + wbd) = R wbd
void fm_traj_sample(const fm_traj *tr, double t, fm_traj_pt *o)
{
    if (tr->n < 2 || !(t >= tr->node[0].t) || !(t <= tr->node[tr->n - 1].t)) {
        hold(tr, t, o);
        return;
    }
    int i = find_seg(tr, t);
    const fm_traj_node *a = &tr->node[i], *b = &tr->node[i + 1];
    const fm_traj_seg *s = &tr->seg[i];
    double ih = 1 / s->h;
    herm H;
    herm_at((t - a->t) * ih, &H);

    // position: tangents h v
    double dp[3], m0[3], m1[3];
    for (int k = 0; k < 3; k++) {
        dp[k] = b->p[k] - a->p[k];
        m0[k] = s->h * a->v[k];
        m1[k] = s->h * b->v[k];
    }
    herm_eval(&H, ih, a->p, dp, m0, m1, o->p, o->pd, o->pdd);

    // orientation
    double phi[3], phid[3], phidd[3], E[9], wb[3], wbd[3];
    herm_eval(&H, ih, s->phi0, s->dphi, s->m0, s->m1, phi, phid, phidd);
    fm_so3_exp_d2(phi, phid, phidd, E, wb, wbd);
    fm_so3_mul(s->F, E, o->R);
    fm_so3_apply(o->R, wb, o->w);
    fm_so3_apply(o->R, wbd, o->wd);
    o->seg = i;
}

//---- insertion ----

// whether every vector of the segment's orientation cubic lies on one
// line: then exp(-phi_m) exp(phi(s)) = exp(phi(s) - phi_m), so the
// part after an inserted node is a cubic again in the node's own frame
static int seg_one_axis(const fm_traj_seg *s)
{
    const double *v[4] = {s->phi0, s->dphi, s->m0, s->m1};
    const double *u = v[0];
    for (int k = 1; k < 4; k++)
        if (fm_v3_norm(v[k]) > fm_v3_norm(u))
            u = v[k];
    double nu = fm_v3_norm(u);
    for (int k = 0; k < 4; k++) {
        double c[3];
        fm_v3_cross(v[k], u, c);
        if (fm_v3_norm(c) > 1e-14 * nu * fm_v3_norm(v[k]))
            return 0;
    }
    return 1;
}

// The new node is the sample at t.  Its position cubics are the old one
// restricted to each side (a cubic is fixed by its end values and slopes).
// Its orientation keeps the segment's frame F: each side is then F
// exp(cubic restricted), the old curve, as long as log(F^T R_m) returns
// the cubic's own phi(s_m), i.e. |phi(s_m)| < pi.
int fm_traj_insert(fm_traj *tr, double t, int *index, fm_error *err)
{
    if (fm_traj_check(tr, err))
        return failed(err);
    if (!(t > tr->node[0].t && t < tr->node[tr->n - 1].t)) {
        fm_error_set(err, FM_BADINPUT, "cannot insert a node at %.17g s: "
                     "outside the trajectory's (%.17g, %.17g) s", t,
                     tr->node[0].t, tr->node[tr->n - 1].t);
        return failed(err);
    }
    int i = find_seg(tr, t);
    if (t == tr->node[i].t) {
        if (index)
            *index = i;
        return FM_OK; // already a node there
    }
    const fm_traj_seg *s = &tr->seg[i];
    fm_traj_pt pt;
    fm_traj_sample(tr, t, &pt);
    double phi[3], M[9];
    fm_so3_tmul(s->F, pt.R, M);
    fm_so3_log(M, phi);
    // the branch check: log gave back the cubic's phi(s_m) (not its 2 pi
    // alias); the cubic itself is recomputed here for the comparison
    herm H;
    double ph[3], d1[3], d2[3];
    herm_at((t - tr->node[i].t) / s->h, &H);
    herm_eval(&H, 1 / s->h, s->phi0, s->dphi, s->m0, s->m1, ph, d1, d2);
    double dev[3] = {phi[0] - ph[0], phi[1] - ph[1], phi[2] - ph[2]};
    if (fm_v3_norm(dev) > 1e-9) {
        fm_error_set(err, FM_FAIL, "cannot insert a node at %.17g s: the "
                     "orientation there is more than 180 deg from its "
                     "segment's frame", t);
        return failed(err);
    }
    fm_traj_node nd = {.t = t};
    memcpy(nd.p, pt.p, sizeof nd.p);
    memcpy(nd.R, pt.R, sizeof nd.R);
    memcpy(nd.v, pt.pd, sizeof nd.v);
    memcpy(nd.w, pt.w, sizeof nd.w);
    // a frame only where the curve needs one: not for a constant or
    // one-axis orientation, whose files stay plain
    double rest[3];
    for (int k = 0; k < 3; k++)
        rest[k] = s->phi0[k] + s->dphi[k] - ph[k];
    nd.has_frame = !(seg_one_axis(s) && fm_v3_norm(rest) < M_PI - 1e-6);
    memcpy(nd.frame, s->F, sizeof nd.frame);
    if (!nd.has_frame)
        memset(nd.frame, 0, sizeof nd.frame);

    if (grow(tr, err))
        return failed(err);
    memmove(tr->node + i + 2, tr->node + i + 1,
            sizeof *tr->node * (size_t)(tr->n - i - 1));
    memmove(tr->seg + i + 2, tr->seg + i + 1,
            sizeof *tr->seg * (size_t)(tr->n - i - 2));
    tr->node[i + 1] = nd;
    tr->n++;
    seg_update(tr, i);
    seg_update(tr, i + 1);
    if (index)
        *index = i + 1;
    return FM_OK;
}

//---- nodes of a milling path ----

typedef struct path_ctx {
    double T[12];   // stock frame in the base frame
    double R[9];    // TCP orientation, base frame
    fm_traj tr;
} path_ctx;

// append the node at stock point x with stock-frame velocity vel
static int path_node(path_ctx *c, double t, const double x[3],
                     const double vel[3], const fm_move *m, fm_error *err)
{
    fm_traj_node nd = {.t = t};
    fm_se3_apply(c->T, x, nd.p);
    fm_so3_apply(c->T + 3, vel, nd.v);
    memcpy(nd.R, c->R, sizeof nd.R);
    if (c->tr.n > 0 && !(t > c->tr.node[c->tr.n - 1].t)) {
        fm_error_set(err, FM_BADINPUT, "move at line %d, column %d is too "
                     "short to time after %.17g s", m->line, m->col,
                     c->tr.node[c->tr.n - 1].t);
        return -1;
    }
    return fm_traj_add_node(&c->tr, &nd, err) ? -1 : 0;
}

// x = a + k u
static void along(const double a[3], double k, const double u[3],
                  double x[3])
{
    for (int i = 0; i < 3; i++)
        x[i] = a[i] + k * u[i];
}

// the nodes of one move a -> b after the one at a (time *t, at rest):
// trapezoidal speed when the move holds both ramps with some cruise left,
// triangular otherwise.  Each ramp is one Hermite segment from v = 0 to
// v = V over V^2/(2 accel) and V/accel, which is exactly the parabola
// x = accel t^2 / 2 (docs/trajectory.md).
static int path_move(path_ctx *c, const double a[3], const fm_move *m,
                     double accel, double *t, fm_error *err)
{
    double u[3] = {m->to[0] - a[0], m->to[1] - a[1], m->to[2] - a[2]};
    double L = fm_v3_norm(u), F = m->speed;
    if (L == 0)
        return 0; // no motion, no node: the tool already rests there
    for (int k = 0; k < 3; k++)
        u[k] /= L;
    double La = F * F / (2 * accel), x[3], vel[3];
    double cruise = L - 2 * La;
    if (cruise > 1e-9 * L) {
        double ta = F / accel;
        for (int k = 0; k < 3; k++)
            vel[k] = F * u[k];
        along(a, La, u, x);
        if (path_node(c, *t += ta, x, vel, m, err))
            return -1;
        along(m->to, -La, u, x);
        if (path_node(c, *t += cruise / F, x, vel, m, err))
            return -1;
        *t += ta;
    } else {
        double V = sqrt(accel * L), tv = V / accel;
        for (int k = 0; k < 3; k++)
            vel[k] = V * u[k];
        along(a, 0.5 * L, u, x);
        if (path_node(c, *t += tv, x, vel, m, err))
            return -1;
        *t += tv;
    }
    double rest[3] = {0, 0, 0};
    return path_node(c, *t, m->to, rest, m, err);
}

// check the inputs, then one rest node at the start and path_move for each move
int fm_traj_from_path(fm_traj *out, const fm_path *path,
                      const double placement[6], const double R_tool[9],
                      double accel, fm_error *err)
{
    if (!(accel > 0) || !isfinite(accel)) {
        fm_error_set(err, FM_BADINPUT, "the acceleration must be positive "
                     "and finite, got %g m/s^2", accel);
        return failed(err);
    }
    if (!finite_n(placement, 6) || !finite_n(path->start, 3)) {
        fm_error_set(err, FM_BADINPUT, "the placement or the path start is "
                     "not finite");
        return failed(err);
    }
    if (!(fm_so3_ortho_err(R_tool) <= ROT_TOL)) {
        fm_error_set(err, FM_BADINPUT, "the tool orientation is not a "
                     "rotation (orthonormal within 1e-9, det +1)");
        return failed(err);
    }
    for (int i = 0; i < path->n; i++) {
        const fm_move *m = &path->move[i];
        if (!finite_n(m->to, 3) || !(m->speed > 0) || !isfinite(m->speed)) {
            fm_error_set(err, FM_BADINPUT, "move at line %d, column %d: "
                         "needs a finite end point and a positive speed",
                         m->line, m->col);
            return failed(err);
        }
    }
    path_ctx c = {.tr = {0}};
    fm_se3_from_xyzrpy(placement, c.T);
    fm_so3_mul(c.T + 3, R_tool, c.R);
    double t = 0, rest[3] = {0, 0, 0};
    const fm_move start = {.line = 0};
    const double *a = path->start;
    int rc = path_node(&c, t, a, rest, &start, err);
    for (int i = 0; i < path->n && !rc; i++) {
        rc = path_move(&c, a, &path->move[i], accel, &t, err);
        a = path->move[i].to;
    }
    if (!rc && c.tr.n < 2) {
        fm_error_set(err, FM_BADINPUT, "the path does not move: no "
                     "trajectory");
        rc = -1;
    }
    if (rc) {
        fm_traj_free(&c.tr);
        return failed(err);
    }
    replace(out, &c.tr);
    return FM_OK;
}

//---- node files ----

static const char *const file_keys[] = {"nodes", NULL};
static const char *const node_keys[] = {"t", "p", "R", "rpy", "v", "w",
                                        "frame", NULL};

// the SI value of a number written in file units (x * scale): the
// conversion put_num checks its output against
static double from_file(const char *s, long double scale)
{
    if (scale == 1)
        return fm_strtod(s, NULL);
    return (double)(fm_strtold(s, NULL) / scale);
}

// A number in file units, as SI.  fm_ynum checks it (strict grammar,
// expressions, file:line:col); a plain literal is then converted by
// from_file, which reads what put_num wrote back as the same double.
static int get_num(fm_ydoc *d, yaml_node_t *n, long double scale,
                   double *out, fm_error *err)
{
    double v;
    if (fm_ynum(d, n, &v, err))
        return -1;
    const char *s = (const char *)n->data.scalar.value;
    char *end;
    (void)strtold(s, &end);
    *out = end == s + n->data.scalar.length ? from_file(s, scale)
                                            : (double)(v / scale);
    return 0;
}

// a list of len numbers in file units, as SI
static int get_vec(fm_ydoc *d, yaml_node_t *n, int len, long double scale,
                   double *out, fm_error *err)
{
    if (!fm_yis_seq(n) || fm_yseq_len(n) != len)
        return fm_yerr(d, n, err, "expected a list of %d numbers", len);
    for (int i = 0; i < len; i++)
        if (get_num(d, fm_yseq_at(d, n, i), scale, out + i, err))
            return -1;
    return 0;
}

// a rotation given as 9 numbers, row-major
static int get_rot(fm_ydoc *d, yaml_node_t *n, double R[9], fm_error *err)
{
    if (get_vec(d, n, 9, 1, R, err))
        return -1;
    double e = fm_so3_ortho_err(R);
    if (!(e <= ROT_TOL))
        return fm_yerr(d, n, err, "not a rotation: off orthonormal by %.3g "
                       "(tolerance 1e-9, det must be +1)", e);
    return 0;
}

// node i of a file; t_prev is the time of node i-1
static int read_node(fm_ydoc *d, yaml_node_t *m, int i, double t_prev,
                     fm_traj_node *nd, fm_error *err)
{
    memset(nd, 0, sizeof *nd);
    if (!fm_yis_map(m))
        return fm_yerr(d, m, err, "node %d: expected a mapping with t, p, "
                       "R or rpy, v, w", i);
    if (fm_ymap_check(d, m, node_keys, err))
        return -1;
    yaml_node_t *v;
    if (!(v = fm_ymap_need(d, m, "t", err)) || get_num(d, v, 1, &nd->t, err))
        return -1;
    if (i > 0 && !(nd->t > t_prev))
        return fm_yerr(d, v, err, "time %.17g s is not after the previous "
                       "node's %.17g s", nd->t, t_prev);
    if (!(v = fm_ymap_need(d, m, "p", err)) ||
        get_vec(d, v, 3, TO_MM, nd->p, err))
        return -1;
    yaml_node_t *R = fm_ymap_get(d, m, "R"), *rpy = fm_ymap_get(d, m, "rpy");
    if (R && rpy)
        return fm_yerr(d, rpy, err, "give the orientation as 'R' or 'rpy', "
                       "not both");
    if (R) {
        if (get_rot(d, R, nd->R, err))
            return -1;
    } else if (rpy) {
        double a[3];
        if (get_vec(d, rpy, 3, TO_DEG, a, err))
            return -1;
        fm_so3_from_rpy(a, nd->R);
    } else {
        return fm_yerr(d, m, err, "node %d: missing 'R' or 'rpy'", i);
    }
    // absent velocities are zero: a node at rest
    if ((v = fm_ymap_get(d, m, "v")) && get_vec(d, v, 3, TO_MM, nd->v, err))
        return -1;
    if ((v = fm_ymap_get(d, m, "w")) && get_vec(d, v, 3, TO_DEG, nd->w, err))
        return -1;
    if ((v = fm_ymap_get(d, m, "frame"))) {
        if (get_rot(d, v, nd->frame, err))
            return -1;
        nd->has_frame = 1;
    }
    return 0;
}

// every node of the list, or nothing
int fm_traj_read(fm_traj *out, fm_ydoc *d, yaml_node_t *list, fm_error *err)
{
    if (!fm_yis_seq(list)) {
        fm_yerr(d, list, err, "'nodes' must be a list of nodes");
        return failed(err);
    }
    int n = fm_yseq_len(list);
    if (n < 2) {
        fm_yerr(d, list, err, "a trajectory needs at least 2 nodes, got %d",
                n);
        return failed(err);
    }
    fm_traj tr = {0};
    fm_traj_node nd = {0};
    for (int i = 0; i < n; i++) {
        double t_prev = nd.t;
        if (read_node(d, fm_yseq_at(d, list, i), i, t_prev, &nd, err) ||
            fm_traj_add_node(&tr, &nd, err)) {
            fm_traj_free(&tr);
            return failed(err);
        }
    }
    replace(out, &tr);
    return FM_OK;
}

// a node file: its only key is nodes
int fm_traj_load(fm_traj *out, const char *file, fm_error *err)
{
    fm_ydoc d;
    if (fm_ydoc_load(&d, file, err))
        return failed(err);
    yaml_node_t *root = fm_ydoc_root(&d), *list;
    int rc = FM_OK;
    if (!fm_yis_map(root)) {
        fm_yerr(&d, root, err, "a node file is a mapping with 'nodes'");
        rc = failed(err);
    } else if (fm_ymap_check(&d, root, file_keys, err) ||
               !(list = fm_ymap_need(&d, root, "nodes", err))) {
        rc = failed(err);
    } else {
        rc = fm_traj_read(out, &d, list, err);
    }
    fm_ydoc_free(&d);
    return rc;
}

// x * scale in the fewest digits, from 15, that from_file turns back into
// exactly x.  %.17g alone is not enough once scaled: mm / 1000 in double
// misses some doubles.  x * 1000 is exact in long double's 64 bits and
// x * 180/pi within 2^-63, so 21 digits always succeed on x86-64.
static void put_num(FILE *f, double x, long double scale)
{
    char buf[48];
    for (int prec = 15; prec <= 21; prec++) {
        snprintf(buf, sizeof buf, "%.*Lg", prec, (long double)x * scale);
        if (from_file(buf, scale) == x)
            break;
    }
    fputs(buf, f);
}

// a key and its list of numbers in file units
static void put_vec(FILE *f, const char *key, const double *x, int n,
                    long double scale)
{
    fprintf(f, "    %s: [", key);
    for (int i = 0; i < n; i++) {
        if (i)
            fputs(", ", f);
        put_num(f, x[i], scale);
    }
    fputs("]\n", f);
}

// the units comment and the nodes list, numbers with '.' whatever the
// program's locale
void fm_traj_write(const fm_traj *tr, FILE *f)
{
    locale_t loc = fm_locale_c();
    fputs("# t s, p mm, R row-major rotation (z = tool axis), v mm/s, "
          "w deg/s;\n# base frame; frame: the rotation the next segment "
          "turns in\nnodes:\n", f);
    for (int i = 0; i < tr->n; i++) {
        const fm_traj_node *nd = &tr->node[i];
        fputs("  - t: ", f);
        put_num(f, nd->t, 1);
        fputc('\n', f);
        put_vec(f, "p", nd->p, 3, TO_MM);
        put_vec(f, "R", nd->R, 9, 1);
        put_vec(f, "v", nd->v, 3, TO_MM);
        put_vec(f, "w", nd->w, 3, TO_DEG);
        if (nd->has_frame)
            put_vec(f, "frame", nd->frame, 9, 1);
    }
    fm_locale_restore(loc);
}

// a whole node file through a temporary (base/out.h)
int fm_traj_save(const fm_traj *tr, const char *file, fm_error *err)
{
    fm_out o;
    FILE *f = fm_out_open(&o, file, err);
    if (!f)
        return failed(err);
    fputs("# flexmill trajectory nodes (docs/trajectory.md)\n", f);
    fm_traj_write(tr, f);
    return fm_out_commit(&o, err) ? failed(err) : FM_OK;
}
