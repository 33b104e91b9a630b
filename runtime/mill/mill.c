/* mill.c: one milling run, step by step: chip thickness from the chip
 * memory and the stock, mechanistic forces (eq. 6), material removal.
 *
 * Chip thickness (docs/milling.md): every axial slice keeps a memory over
 * the angle theta around the tool axis (a fixed reference frame, so
 * theta belongs to the stock, not to the spinning tool) of the slice
 * centre c_prev(theta) at the moment a tooth last swept theta beyond the
 * previous envelope.  The tooth now at theta cuts
 *     h = (c_now - c_prev(theta)) . u(theta),  clipped at >= 0,
 * which is f_z sin(phi) in a steady straight cut, follows any relative
 * motion (deflection, vibration, regeneration) and keeps the older surface
 * where a tooth jumped out of the cut.  The stock only says where material
 * is: h is limited by the length of material along -u from the edge
 * point, which handles entry, exit, walls and the top face.  The stock is
 * therefore cut behind the teeth, never closer than `lag` of spindle
 * rotation, so that it never removes the chip before a tooth takes it.
 */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "mill/mill.h"

// a memory cell: the slice centre when a tooth last swept this angle, and
// the spindle angle then (-inf: never swept); and the same for the sweep
// before, which a tooth reads where it has itself just swept the cell
typedef struct chipcell {
    double c[3];
    double stamp;
    double pc[3];
    double pstamp;
} chipcell;

// a past pose waiting for removal
typedef struct pastpose {
    double tip[3], axis[3];
    double phi;
} pastpose;

// one slice of one tooth in the current step
typedef struct slicechip {
    double h;     /* chip, m (0: not cutting) */
    double hmem;  /* chip from the memory alone (<= 0: behind the edge) */
    double d[3];  /* c_now - c_prev: the relative motion since the last sweep */
    int mem;      /* d is valid (the angle was swept before) */
} slicechip;

// the buffers a state owns, in the order of owned[] below
enum { BUF_MEM, BUF_UB, BUF_RING, BUF_SC, NBUF };

struct fm_mill {
    // every buffer the state owns: owned[] sizes, copies and frees them
    // all, and a static assertion fails when one is added here only
    union {
        struct {
            chipcell *mem;    /* ns * bins: chip memory over (slice, angle) */
            double (*ub)[3];  /* bins: unit direction of each memory angle */
            pastpose *ring;   /* ring_cap: poses not yet removed (ring)     */
            struct slicechip *sc; /* ns: scratch of one tooth, per slice   */
        };
        void *buf[NBUF];
    };
    fm_mill_cfg cfg;
    fm_stock *stock;          /* borrowed */
    // derived constants
    double radius, pitch, kbeta, ke_dz[3], lag;
    double cos_dk, sin_dk;   /* rotation of the edge from one slice to the next */
    int ns, bins;
    double slo[3], shi[3];   /* stock bounds */
    // the reference frame of the memory angles
    double xref[3], yref[3];
    int have_ref;
    // previous step
    int have_prev;
    double prev_tip[3], prev_axis[3], prev_phi, prev_delta;
    // the removal ring's state
    int ring_cap, ring_head, ring_len;
    fm_cyl last_cut;
    int have_cut;
    long steps, cuts, slices;
};

// the owned buffers: element size, count, and whether a checkpoint copies
// the contents (the scratch is rewritten before it is read)
static const struct {
    size_t elem;
    int copy;
} owned[NBUF] = {
    [BUF_MEM] = {sizeof(chipcell), 1},
    [BUF_UB] = {sizeof(double[3]), 1},
    [BUF_RING] = {sizeof(pastpose), 1},
    [BUF_SC] = {sizeof(slicechip), 0},
};
_Static_assert(offsetof(struct fm_mill, cfg) == sizeof(void *) * NBUF,
               "a pointer in fm_mill's owned buffers is missing in owned[]");

// elements of owned buffer i
static size_t owned_count(const fm_mill *m, int i)
{
    switch (i) {
    case BUF_MEM: return (size_t)m->ns * (size_t)m->bins;
    case BUF_UB: return (size_t)m->bins;
    case BUF_RING: return (size_t)m->ring_cap;
    default: return (size_t)m->ns;
    }
}

// allocate every owned buffer at the sizes m says; FM_FAIL if one fails
// (the others are then still freed by fm_mill_free)
static int owned_alloc(fm_mill *m)
{
    for (int i = 0; i < NBUF; i++)
        if (!(m->buf[i] = malloc(owned[i].elem * owned_count(m, i) + 1)))
            return FM_FAIL;
    return FM_OK;
}

/* slices at the limit of the engaged length are evaluated again at this
 * many heights: the limit then moves in steps of dz / FM_MILL_SUB, which
 * is what bounds the instantaneous force error */
#define FM_MILL_SUB 4

//---- small vector helpers ----

// a . b
static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// min and max without libm's NaN handling (no NaN reaches them here)
static inline double lesser(double a, double b) { return a < b ? a : b; }
static inline double greater(double a, double b) { return a > b ? a : b; }

// c = a x b
static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

//---- configuration ----

// the resolution jobs use unless they say otherwise
void fm_mill_cfg_defaults(fm_mill_cfg *c)
{
    c->dir = -1;
    c->dz = 0.1e-3;
    c->bins = 180;
    c->removal_every = 360;
}

// reject a configuration the state could not hold
static int check_cfg(const fm_mill_cfg *c, fm_error *err)
{
    if (fm_tool_check(&c->tool, err))
        return FM_BADINPUT;
    if (c->dir != -1 && c->dir != 1)
        fm_error_set(err, FM_BADINPUT, "spindle direction must be -1 (M3) "
                     "or +1 (M4)");
    else if (!(c->dz > 0) || c->tool.flute_len / c->dz > 100000)
        fm_error_set(err, FM_BADINPUT, "slice height %g m: need 0 < dz and "
                     "at most 100000 slices", c->dz);
    else if (c->bins < 8 || c->bins > 100000)
        fm_error_set(err, FM_BADINPUT, "chip memory bins %d out of "
                     "[8, 100000]", c->bins);
    else if (c->removal_every < 1 || c->removal_every > 100000)
        fm_error_set(err, FM_BADINPUT, "removal interval %d steps out of "
                     "[1, 100000]", c->removal_every);
    else
        return FM_OK;
    return FM_BADINPUT;
}

// an empty chip memory and ring for a run on stock
fm_mill *fm_mill_new(const fm_mill_cfg *cfg, fm_stock *stock, fm_error *err)
{
    if (check_cfg(cfg, err))
        return NULL;
    if (!stock) {
        fm_error_set(err, FM_FAIL, "milling without a stock");
        return NULL;
    }
    fm_mill *m = calloc(1, sizeof *m);
    if (!m)
        goto nomem;
    m->cfg = *cfg;
    m->stock = stock;
    m->radius = cfg->tool.diameter / 2;
    m->pitch = 2 * M_PI / cfg->tool.teeth;
    m->kbeta = 2 * tan(cfg->tool.helix) / cfg->tool.diameter;
    fm_material_edge_dz(&cfg->mat, cfg->tool.helix, m->ke_dz);
    // a revolution and three pitches: the stock's last cut stays clear of
    // the chip by several feeds, more than the dexel columns misplace a
    // boundary across the rays, also at a wall where the chip tends to 0
    m->lag = 2 * M_PI + 3 * m->pitch;
    m->ns = (int)ceil(cfg->tool.flute_len / cfg->dz - 1e-9);
    m->bins = cfg->bins;
    double dk = -cfg->dir * m->kbeta * cfg->dz;
    m->cos_dk = cos(dk);
    m->sin_dk = sin(dk);
    double sp;
    fm_stock_bounds(stock, m->slo, m->shi, &sp);
    m->ring_cap = 1024;
    if (owned_alloc(m))
        goto nomem;
    for (size_t i = 0; i < (size_t)m->ns * (size_t)m->bins; i++) {
        memset(&m->mem[i], 0, sizeof m->mem[i]);
        m->mem[i].stamp = m->mem[i].pstamp = -INFINITY;
    }
    return m;
nomem:
    fm_mill_free(m);
    fm_error_set(err, FM_FAIL, "out of memory for the milling state");
    return NULL;
}

// a deep copy of src bound to another stock: the scalars, then every
// owned buffer at src's size
fm_mill *fm_mill_copy(const fm_mill *src, fm_stock *stock, fm_error *err)
{
    if (!stock) {
        fm_error_set(err, FM_FAIL, "milling without a stock");
        return NULL;
    }
    fm_mill *m = malloc(sizeof *m);
    if (!m)
        goto nomem;
    *m = *src;
    m->stock = stock;
    for (int i = 0; i < NBUF; i++)
        m->buf[i] = NULL;
    if (owned_alloc(m))
        goto nomem;
    for (int i = 0; i < NBUF; i++)
        if (owned[i].copy)
            memcpy(m->buf[i], src->buf[i], owned[i].elem * owned_count(m, i));
    return m;
nomem:
    fm_mill_free(m);
    fm_error_set(err, FM_FAIL, "out of memory copying the milling state");
    return NULL;
}

// everything the state owns (not the stock)
void fm_mill_free(fm_mill *m)
{
    if (!m)
        return;
    for (int i = 0; i < NBUF; i++)
        free(m->buf[i]);
    free(m);
}

long fm_mill_steps(const fm_mill *m) { return m->steps; }
long fm_mill_cuts(const fm_mill *m) { return m->cuts; }
long fm_mill_slices(const fm_mill *m) { return m->slices; }

// heap held by the state
size_t fm_mill_bytes(const fm_mill *m)
{
    size_t b = sizeof *m;
    for (int i = 0; i < NBUF; i++)
        b += owned[i].elem * owned_count(m, i);
    return b;
}

//---- chip memory ----

// floor of a memory-angle coordinate by a conversion, which gcc emits in
// fewer instructions than floor without SSE4.1 (2% of a step's); exact:
// below 2^52 the conversion truncates an exact value; beyond, or NaN, floor
static inline double floor_bin(double x)
{
    if (!(fabs(x) < 4503599627370496.0))
        return floor(x);
    double t = (double)(long long)x;
    return t > x ? t - 1 : t;
}

// the reference frame of the memory angles: the tool frame at the first
// step (theta' = dir * geometric angle, so it grows with the rotation)
static void set_reference(fm_mill *m, const double *xt, const double *yt)
{
    memcpy(m->xref, xt, sizeof m->xref);
    memcpy(m->yref, yt, sizeof m->yref);
    for (int b = 0; b < m->bins; b++) {
        double g = m->cfg.dir * 2 * M_PI * b / m->bins;
        for (int i = 0; i < 3; i++)
            m->ub[b][i] = cos(g) * xt[i] + sin(g) * yt[i];
    }
    m->have_ref = 1;
}

// what a cell held before the tooth now reading it came by: its last
// sweep, or the one before when this tooth swept it on its current pass;
// NULL if none.  *stamp is set on every path (-inf with NULL): an output
// left unset on one path is what -O3 rightly warned about in chip_read
static const double *cell_view(const fm_mill *m, const chipcell *c,
                               double phi, double *stamp)
{
    double lim = phi - 0.5 * m->pitch;
    *stamp = -INFINITY;
    if (c->stamp != -INFINITY && c->stamp <= lim) {
        *stamp = c->stamp;
        return c->c;
    }
    if (c->pstamp != -INFINITY && c->pstamp <= lim) {
        *stamp = c->pstamp;
        return c->pc;
    }
    return NULL;
}

// the previous envelope's slice centre at angle th (rotation coordinate);
// 0 if the angle was never swept.  Interpolates between two memory angles
// of the same sweep, the most recent such pair around th: where a tooth
// left the envelope (a wall, a jump out of the cut) the angles past it
// keep an older sweep, and mixing sweeps would bend the surface.
static int chip_read(const fm_mill *m, const chipcell *row, double th,
                     double phi, double c[3])
{
    double x = th / (2 * M_PI) * m->bins, fl = floor_bin(x), f = x - fl;
    long b = (long)fl % m->bins;
    b += b < 0 ? m->bins : 0;
    const double *v[4];
    double st[4];
    for (int i = 0; i < 4; i++) {
        long c = b - 1 + i; /* one bin around b: wrap without dividing */
        c += c < 0 ? m->bins : c >= m->bins ? -m->bins : 0;
        v[i] = cell_view(m, &row[c], phi, &st[i]);
    }
    // pairs (b, b+1), (b+1, b+2), (b-1, b) as indices into v[]
    static const int first[3] = {1, 2, 0};
    int best = -1;
    double best_stamp = -INFINITY;
    for (int p = 0; p < 3; p++) {
        int i = first[p];
        if (!v[i] || !v[i + 1] || fabs(st[i] - st[i + 1]) > 0.5 * m->pitch)
            continue;
        double s0 = lesser(st[i], st[i + 1]);
        if (best < 0 || s0 > best_stamp + 0.5 * m->pitch) {
            best = p;
            best_stamp = s0;
        }
    }
    if (best < 0) {
        // no pair: the nearest angle alone
        int i = f < 0.5 ? 1 : 2;
        if (!v[i])
            i = 3 - i;
        if (!v[i])
            return 0;
        memcpy(c, v[i], 3 * sizeof *c);
        return 1;
    }
    int i = first[best];
    double t = f + 1 - i; /* position of th from v[i], in bins */
    for (int k = 0; k < 3; k++)
        c[k] = v[i][k] + t * (v[i + 1][k] - v[i][k]);
    return 1;
}

// record the sweep of a tooth from angle th0 (centre c0, spindle phi0) to
// th1 (c1, phi1) on the memory angles in between; an angle keeps its older
// value where the tooth stayed inside that envelope (it cut nothing there)
static void chip_write(const fm_mill *m, chipcell *row, double th0,
                       double th1, const double *c0, const double *c1,
                       double phi0, double phi1)
{
    double scale = m->bins / (2 * M_PI);
    double x0 = th0 * scale, x1 = th1 * scale;
    if (!(x1 > x0))
        return;
    double first = floor_bin(x0) + 1, last = floor_bin(x1);
    if (last - first >= m->bins)
        first = last - m->bins + 1;
    for (double x = first; x <= last; x += 1) {
        double f = (x - x0) / (x1 - x0), c[3];
        long b = (long)x % m->bins;
        b += b < 0 ? m->bins : 0;
        for (int i = 0; i < 3; i++)
            c[i] = c0[i] + f * (c1[i] - c0[i]);
        chipcell *cell = &row[b];
        if (cell->stamp != -INFINITY) {
            double d[3] = {c[0] - cell->c[0], c[1] - cell->c[1],
                           c[2] - cell->c[2]};
            if (dot3(d, m->ub[b]) <= 0)
                continue;
        }
        memcpy(cell->pc, cell->c, sizeof cell->pc);
        cell->pstamp = cell->stamp;
        memcpy(cell->c, c, sizeof cell->c);
        cell->stamp = phi0 + f * (phi1 - phi0);
    }
}

//---- material removal ----

// ring entry k counted from the oldest
static const pastpose *ring_at(const fm_mill *m, int k)
{
    return &m->ring[(m->ring_head + k) % m->ring_cap];
}

// the chords of one removal, swept together by fm_stock_cut_path: each
// ray is then visited once, not once per chord (a vibrating tool makes
// tens of chords per removal)
#define FM_MILL_PATH 64
typedef struct cutpath {
    fm_cyl c[FM_MILL_PATH];
    int n;
} cutpath;

// sweep the chords gathered so far, keeping the last pose as the start
static void path_flush(fm_mill *m, cutpath *cp)
{
    if (cp->n > 1)
        fm_stock_cut_path(m->stock, cp->c, cp->n);
    if (cp->n > 0) {
        cp->c[0] = cp->c[cp->n - 1];
        cp->n = 1;
    }
}

// one more chord: the cylinder from the last cut pose to p
static void cut_one(fm_mill *m, cutpath *cp, const pastpose *p)
{
    fm_cyl b = {{p->tip[0], p->tip[1], p->tip[2]},
                {p->axis[0], p->axis[1], p->axis[2]},
                m->radius, m->cfg.tool.flute_len};
    if (!m->have_cut) {
        m->last_cut = b;
        m->have_cut = 1;
    }
    if (cp->n == 0)
        cp->c[cp->n++] = m->last_cut;
    cp->c[cp->n++] = b;
    m->last_cut = b;
    m->cuts++;
    if (cp->n == FM_MILL_PATH)
        path_flush(m, cp);
}

// distance of x from the segment a-b
static double off_segment(const double *x, const double *a, const double *b)
{
    double ab[3], ax[3], t = 0, l2 = 0, d2 = 0;
    for (int i = 0; i < 3; i++) {
        ab[i] = b[i] - a[i];
        ax[i] = x[i] - a[i];
        l2 += ab[i] * ab[i];
        t += ab[i] * ax[i];
    }
    t = l2 > 0 ? fmin(1, fmax(0, t / l2)) : 0;
    for (int i = 0; i < 3; i++) {
        double d = ax[i] - t * ab[i];
        d2 += d * d;
    }
    return sqrt(d2);
}

/* Remove the material swept up to ring entry k (from the head) and drop
 * the entries up to it.  One sweep covers as many poses as lie within
 * FM_MILL_CHORD_TOL of a straight chord no longer than a fifth of the
 * radius: a straight cut costs one sweep per call, a vibrating tool a few
 * (fm_stock_cut was also measured to lose material on sweeps of tens of
 * mm). */
#define FM_MILL_CHORD_TOL 1e-6
static void cut_to(fm_mill *m, int k)
{
    double piece = m->radius / 5;
    int start = -1; /* the pose the last sweep ended at; -1: m->last_cut */
    cutpath cp = {.n = 0};
    if (!m->have_cut) {
        cut_one(m, &cp, ring_at(m, 0)); /* the first pose: nothing swept yet */
        start = 0;
    }
    for (int i = start + 1; i <= k; i++) {
        const double *a = start < 0 ? m->last_cut.tip : ring_at(m, start)->tip;
        const double *x = ring_at(m, i)->tip;
        double d2 = 0;
        for (int c = 0; c < 3; c++)
            d2 += (x[c] - a[c]) * (x[c] - a[c]);
        // would the chord to i still stand for the poses before it?
        int split = d2 > piece * piece;
        if (!split && i - start >= 2)
            split = off_segment(ring_at(m, (start + i) / 2)->tip, a, x) >
                    FM_MILL_CHORD_TOL;
        if (split && i - 1 > start) {
            cut_one(m, &cp, ring_at(m, i - 1));
            start = i - 1;
        }
    }
    if (k > start)
        cut_one(m, &cp, ring_at(m, k));
    path_flush(m, &cp);
    m->ring_head = (m->ring_head + k + 1) % m->ring_cap;
    m->ring_len -= k + 1;
}

// room for one more pose, growing (and unwrapping) the ring when the lag
// spans more steps than fit; FM_FAIL, nothing changed, when out of memory
static int ring_reserve(fm_mill *m)
{
    if (m->ring_len < m->ring_cap)
        return FM_OK;
    int cap = 2 * m->ring_cap;
    pastpose *r = cap > 0 ? malloc(sizeof *r * (size_t)cap) : NULL;
    if (!r)
        return FM_FAIL;
    for (int i = 0; i < m->ring_len; i++)
        r[i] = *ring_at(m, i);
    free(m->ring);
    m->ring = r;
    m->ring_cap = cap;
    m->ring_head = 0;
    return FM_OK;
}

// keep a pose for removal (ring_reserve made room)
static void ring_push(fm_mill *m, const double *tip, const double *axis,
                      double phi)
{
    pastpose *p = &m->ring[(m->ring_head + m->ring_len) % m->ring_cap];
    memcpy(p->tip, tip, sizeof p->tip);
    memcpy(p->axis, axis, sizeof p->axis);
    p->phi = phi;
    m->ring_len++;
}

// bring the stock up to the newest pose at least `lag` behind phi
static void remove_behind(fm_mill *m, double phi)
{
    int k = -1;
    for (int i = 0; i < m->ring_len; i++) {
        if (m->ring[(m->ring_head + i) % m->ring_cap].phi > phi - m->lag)
            break;
        k = i;
    }
    if (k >= 0)
        cut_to(m, k);
}

// cut everything still pending, up to the newest pose
int fm_mill_finish(fm_mill *m)
{
    if (m->ring_len > 0)
        cut_to(m, m->ring_len - 1);
    return fm_stock_ok(m->stock) ? FM_OK : FM_FAIL;
}

//---- the step ----

// range [s0, s1] of heights along the axis where a slice disc comes
// within `side` across and `along` along the axis of the stock box; 0 if
// none
static int active_range(const fm_mill *m, const double *tip,
                        const double *a, double side, double along,
                        double *s0, double *s1)
{
    double lo = 0, hi = m->cfg.tool.flute_len;
    for (int i = 0; i < 3; i++) {
        double across = sqrt(fmax(0, 1 - a[i] * a[i]));
        double e = (m->radius + side) * across + along * fabs(a[i]);
        double blo = m->slo[i] - e, bhi = m->shi[i] + e;
        if (fabs(a[i]) < 1e-12) {
            if (tip[i] < blo || tip[i] > bhi)
                return 0;
            continue;
        }
        double t0 = (blo - tip[i]) / a[i], t1 = (bhi - tip[i]) / a[i];
        if (t0 > t1) {
            double t = t0;
            t0 = t1;
            t1 = t;
        }
        lo = fmax(lo, t0);
        hi = fmin(hi, t1);
    }
    *s0 = lo;
    *s1 = hi;
    return lo <= hi;
}

// the tool frame of one step, shared by the slice helpers
typedef struct stepframe {
    const double *tip;
    double xt[3], yt[3], a[3];
    double phi, delta;
} stepframe;

//---- the edge down the helix ----

// cos and sin of a tooth's edge angle psi = dir (a0 - k_beta z) at one
// slice; helix_next turns it by the helix lag to the next slice up
typedef struct helix {
    double c, s;
} helix;

// the edge of the tooth at angle a0 (at z = 0), at height z
static helix helix_at(const fm_mill *m, double a0, double z)
{
    double psi = m->cfg.dir * (a0 - m->kbeta * z);
    return (helix){cos(psi), sin(psi)};
}

// one slice up: rotate by dk = -dir k_beta dz
static void helix_next(const fm_mill *m, helix *h)
{
    double cn = h->c * m->cos_dk - h->s * m->sin_dk;
    h->s = h->s * m->cos_dk + h->c * m->sin_dk;
    h->c = cn;
}

// the edge direction u = cos psi x_t + sin psi y_t
static void helix_dir(const stepframe *sf, const helix *h, double u[3])
{
    for (int i = 0; i < 3; i++)
        u[i] = h->c * sf->xt[i] + h->s * sf->yt[i];
}

// the material along -u from the edge point at height z, at most hmax:
// the chip where the stock limits it
static double edge_material(const fm_mill *m, const stepframe *sf, double z,
                            const double u[3], double hmax)
{
    double e[3], mu[3];
    for (int i = 0; i < 3; i++) {
        e[i] = sf->tip[i] + z * sf->a[i] + m->radius * u[i];
        mu[i] = -u[i];
    }
    return fm_stock_material_along(m->stock, e, mu, hmax);
}

// the chip at height z for tooth angle a0 (at z = 0): the material along
// -u from the edge, at most d . u
static double chip_at(const fm_mill *m, const stepframe *sf, double z,
                      double a0, const slicechip *c, double u[3])
{
    helix h = helix_at(m, a0, z);
    helix_dir(sf, &h, u);
    double hmem = c->mem ? lesser(dot3(c->d, u), m->radius) : m->radius;
    if (hmem <= 0)
        return 0;
    return edge_material(m, sf, z, u, hmem);
}

// eq. 6 for a slice of height dz at z with chip h: force on the tool and
// its moment about the tip, added to F and M
static void add_force(const fm_mill *m, const stepframe *sf, double z,
                      double dz, double h, const double u[3], double F[3],
                      double M[3])
{
    const double *kc = m->cfg.mat.kc, *ke = m->ke_dz, *a = sf->a;
    double ft = (kc[0] * h + ke[0]) * dz, fr = (kc[1] * h + ke[1]) * dz;
    double fa = (kc[2] * h + ke[2]) * dz;
    // the edge moves along t = dir (axis x u)
    double tt[3], df[3], r[3], mom[3];
    cross3(a, u, tt);
    for (int i = 0; i < 3; i++) {
        df[i] = -ft * m->cfg.dir * tt[i] - fr * u[i] - fa * a[i];
        r[i] = z * a[i] + m->radius * u[i];
        F[i] += df[i];
    }
    cross3(r, df, mom);
    for (int i = 0; i < 3; i++)
        M[i] += mom[i];
}

// the force at a pose; commit: also record the sweep in the chip memory,
// the pose for removal, and remove.  FM_FAIL, nothing changed, when the
// ring cannot take the pose
static int evaluate(fm_mill *m, const double pose[12], double phi,
                    fm_mill_out *out, int commit)
{
    if (commit && ring_reserve(m)) {
        memset(out, 0, sizeof *out);
        return FM_FAIL;
    }
    stepframe sf = {.tip = pose,
                    .xt = {pose[3], pose[6], pose[9]},
                    .yt = {pose[4], pose[7], pose[10]},
                    .a = {pose[5], pose[8], pose[11]},
                    .phi = phi};
    const double *tip = pose, *xt = sf.xt, *yt = sf.yt, *a = sf.a;
    const double R = m->radius, dz = m->cfg.dz, s = m->cfg.dir;
    // local sums: the compiler cannot keep *out in registers across calls
    double F[3] = {0, 0, 0}, M[3] = {0, 0, 0}, hmax = 0;
    int engaged = 0;
    // a probe before the first step finds an empty memory: no reference
    if (!m->have_ref && commit)
        set_reference(m, xt, yt);
    // rotation of the tool frame about its axis since the reference
    double delta = m->have_ref ? atan2(dot3(xt, m->yref), dot3(xt, m->xref))
                               : 0;
    sf.delta = delta;
    // the active slices: across the axis the chip memory must fill before
    // the first contact; along it a slice beyond the material never cuts
    double s0, s1;
    int k0 = 0, k1 = -1, kb = -1, kt = -1;
    if (active_range(m, tip, a, 1e-3, 2 * dz, &s0, &s1)) {
        k0 = (int)floor(s0 / dz);
        k1 = (int)floor(s1 / dz);
        if (k0 < 0)
            k0 = 0;
        if (k1 > m->ns - 1)
            k1 = m->ns - 1;
        // the slices holding the ends of the stock box along the axis: an
        // engagement shorter than a slice starts or ends there
        if (active_range(m, tip, a, 0, 0, &s0, &s1)) {
            kb = (int)floor(s0 / dz + 1e-9);
            kt = (int)ceil(s1 / dz - 1e-9) - 1;
        }
    }
    for (int j = 0; j < m->cfg.tool.teeth; j++) {
        double a0 = phi + j * m->pitch, z0 = (k0 + 0.5) * dz;
        helix hx = helix_at(m, a0, z0);
        // every slice: memory, chip
        for (int k = k0; k <= k1; k++) {
            double z = (k + 0.5) * dz, th = a0 - m->kbeta * z + s * delta;
            double u[3], c[3], cm[3];
            slicechip *sc = &m->sc[k];
            helix_dir(&sf, &hx, u);
            for (int i = 0; i < 3; i++)
                c[i] = tip[i] + z * a[i];
            chipcell *row = m->mem + (size_t)k * m->bins;
            double hmem = R;
            sc->mem = chip_read(m, row, th, phi, cm);
            if (sc->mem) {
                for (int i = 0; i < 3; i++)
                    sc->d[i] = c[i] - cm[i];
                hmem = lesser(dot3(sc->d, u), R);
            }
            if (commit && m->have_prev) {
                double th0 = m->prev_phi + j * m->pitch - m->kbeta * z +
                             s * m->prev_delta;
                double c0[3];
                for (int i = 0; i < 3; i++)
                    c0[i] = m->prev_tip[i] + z * m->prev_axis[i];
                chip_write(m, row, th0, th, c0, c, m->prev_phi, phi);
            }
            sc->h = 0;
            sc->hmem = hmem;
            if (hmem > 0)
                sc->h = edge_material(m, &sf, z, u, hmem);
            helix_next(m, &hx);
        }
        // forces; a slice whose neighbour differs in engagement holds a
        // limit of the engaged length, and so may an end of the stock
        // box: evaluate those at FM_MILL_SUB heights
        int cutting = 0;
        hx = helix_at(m, a0, z0);
        for (int k = k0; k <= k1; k++) {
            const slicechip *sc = &m->sc[k];
            int in = sc->h > 0;
            int below = k > k0 && m->sc[k - 1].h > 0;
            int above = k < k1 && m->sc[k + 1].h > 0;
            int end = (k == kb || k == kt) && sc->hmem > 0;
            if (in == below && in == above && !end) {
                if (in) {
                    double u[3];
                    helix_dir(&sf, &hx, u);
                    add_force(m, &sf, (k + 0.5) * dz, dz, sc->h, u, F, M);
                    hmax = greater(hmax, sc->h);
                    cutting = 1;
                }
            } else {
                for (int q = 0; q < FM_MILL_SUB; q++) {
                    double z = (k + (q + 0.5) / FM_MILL_SUB) * dz, u[3];
                    double h = chip_at(m, &sf, z, a0, sc, u);
                    if (h > 0) {
                        add_force(m, &sf, z, dz / FM_MILL_SUB, h, u, F, M);
                        hmax = greater(hmax, h);
                        cutting = 1;
                    }
                }
                m->slices += commit ? FM_MILL_SUB : 0;
            }
            helix_next(m, &hx);
        }
        engaged += cutting;
    }
    memcpy(out->force, F, sizeof F);
    memcpy(out->moment, M, sizeof M);
    out->engaged = engaged;
    out->h_max = hmax;
    if (!commit)
        return FM_OK;
    m->slices += (long)m->cfg.tool.teeth * (k1 - k0 + 1);
    memcpy(m->prev_tip, tip, sizeof m->prev_tip);
    memcpy(m->prev_axis, a, sizeof m->prev_axis);
    m->prev_phi = phi;
    m->prev_delta = delta;
    m->have_prev = 1;
    ring_push(m, tip, a, phi);
    m->steps++;
    if (m->steps % m->cfg.removal_every == 0)
        remove_behind(m, phi);
    return fm_stock_ok(m->stock) ? FM_OK : FM_FAIL;
}

// an accepted step: force, chip memory, removal
int fm_mill_step(fm_mill *m, const double pose[12], double phi,
                 fm_mill_out *out)
{
    return evaluate(m, pose, phi, out, 1);
}

// a trial step: force only
void fm_mill_probe(fm_mill *m, const double pose[12], double phi,
                   fm_mill_out *out)
{
    evaluate(m, pose, phi, out, 0);
}
