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
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "mill.h"

// a memory cell: the slice centre when a tooth swept this angle, and the
// spindle angle then (-inf: never swept)
typedef struct chipcell {
    double c[3];
    double stamp;
} chipcell;

// a past pose waiting for removal
typedef struct pastpose {
    double tip[3], axis[3];
    double phi;
} pastpose;

struct fm_mill {
    fm_mill_cfg cfg;
    fm_stock *stock;
    // derived constants
    double radius, pitch, kbeta, ke_dz[3], lag;
    double cos_dk, sin_dk;   /* rotation of the edge from one slice to the next */
    int ns, bins;
    double slo[3], shi[3];   /* stock bounds */
    // chip memory over (slice, angle) and the directions of the angles
    chipcell *mem;           /* ns * bins */
    double (*ub)[3];         /* bins: unit direction of each memory angle */
    double xref[3], yref[3];
    int have_ref;
    // previous step
    int have_prev;
    double prev_tip[3], prev_axis[3], prev_phi, prev_delta;
    // poses not yet removed from the stock (ring)
    pastpose *ring;
    int ring_cap, ring_head, ring_len;
    fm_cyl last_cut;
    int have_cut;
    long steps, cuts, slices;
};

//---- small vector helpers ----

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

//---- configuration ----

void fm_mill_cfg_defaults(fm_mill_cfg *c)
{
    c->dir = -1;
    c->dz = 0.05e-3;
    c->bins = 180;
    c->removal_every = 90;
}

static int check_cfg(const fm_mill_cfg *c, fm_error *err)
{
    if (fm_tool_check(&c->tool, err))
        return -1;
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
        return 0;
    return -1;
}

fm_mill *fm_mill_new(const fm_mill_cfg *cfg, fm_stock *stock, fm_error *err)
{
    if (check_cfg(cfg, err))
        return NULL;
    fm_mill *m = calloc(1, sizeof *m);
    if (!m)
        goto nomem;
    m->cfg = *cfg;
    m->stock = stock;
    m->radius = cfg->tool.diameter / 2;
    m->pitch = 2 * M_PI / cfg->tool.teeth;
    m->kbeta = 2 * tan(cfg->tool.helix) / cfg->tool.diameter;
    fm_material_edge_dz(&cfg->mat, cfg->tool.helix, m->ke_dz);
    // a revolution and three pitches: near a wall, where the chip tends
    // to zero, the stock's last cut must stay clear of the edge by more
    // than the dexel columns misplace it (one pitch lost 1% of the force)
    m->lag = 2 * M_PI + 3 * m->pitch;
    m->ns = (int)ceil(cfg->tool.flute_len / cfg->dz - 1e-9);
    m->bins = cfg->bins;
    double dk = -cfg->dir * m->kbeta * cfg->dz;
    m->cos_dk = cos(dk);
    m->sin_dk = sin(dk);
    double sp;
    fm_stock_bounds(stock, m->slo, m->shi, &sp);
    m->mem = malloc(sizeof *m->mem * (size_t)m->ns * (size_t)m->bins);
    m->ub = malloc(sizeof *m->ub * (size_t)m->bins);
    m->ring_cap = 1024;
    m->ring = malloc(sizeof *m->ring * (size_t)m->ring_cap);
    if (!m->mem || !m->ub || !m->ring)
        goto nomem;
    for (size_t i = 0; i < (size_t)m->ns * (size_t)m->bins; i++) {
        memset(m->mem[i].c, 0, sizeof m->mem[i].c);
        m->mem[i].stamp = -INFINITY;
    }
    return m;
nomem:
    fm_mill_free(m);
    fm_error_set(err, FM_FAIL, "out of memory for the milling state");
    return NULL;
}

void fm_mill_free(fm_mill *m)
{
    if (!m)
        return;
    free(m->mem);
    free(m->ub);
    free(m->ring);
    free(m);
}

long fm_mill_steps(const fm_mill *m) { return m->steps; }
long fm_mill_cuts(const fm_mill *m) { return m->cuts; }
long fm_mill_slices(const fm_mill *m) { return m->slices; }

size_t fm_mill_bytes(const fm_mill *m)
{
    return sizeof *m + sizeof *m->mem * (size_t)m->ns * (size_t)m->bins +
           sizeof *m->ub * (size_t)m->bins +
           sizeof *m->ring * (size_t)m->ring_cap;
}

//---- chip memory ----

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

// a cell another tooth wrote (not this tooth on its current pass)
static int cell_usable(const fm_mill *m, const chipcell *c, double phi)
{
    return c->stamp != -INFINITY && c->stamp <= phi - 0.5 * m->pitch;
}

// the previous envelope's slice centre at angle th (rotation coordinate);
// 0 if the angle was never swept.  Interpolates between two memory angles
// written on the same pass, the most recent such pair around th: where a
// tooth left the envelope (a wall, a jump out of the cut) the angles past
// it keep an older pass, and mixing passes would bend the surface.
static int chip_read(const fm_mill *m, const chipcell *row, double th,
                     double phi, double c[3])
{
    double x = th / (2 * M_PI) * m->bins, fl = floor(x), f = x - fl;
    long b = ((long)fl % m->bins + m->bins) % m->bins;
    const chipcell *cell[4];
    for (int i = 0; i < 4; i++)
        cell[i] = &row[(b + m->bins - 1 + i) % m->bins];
    // pairs (b, b+1), (b+1, b+2), (b-1, b) as indices into cell[]
    static const int first[3] = {1, 2, 0};
    int best = -1;
    double best_stamp = -INFINITY;
    for (int p = 0; p < 3; p++) {
        const chipcell *c0 = cell[first[p]], *c1 = cell[first[p] + 1];
        if (!cell_usable(m, c0, phi) || !cell_usable(m, c1, phi) ||
            fabs(c0->stamp - c1->stamp) > 0.5 * m->pitch)
            continue;
        double st = fmin(c0->stamp, c1->stamp);
        if (st > best_stamp + 0.5 * m->pitch || best < 0) {
            best = p;
            best_stamp = st;
        }
    }
    if (best < 0) {
        // no pair: the nearest usable angle alone
        const chipcell *c0 = f < 0.5 ? cell[1] : cell[2];
        if (!cell_usable(m, c0, phi))
            c0 = c0 == cell[1] ? cell[2] : cell[1];
        if (!cell_usable(m, c0, phi))
            return 0;
        memcpy(c, c0->c, 3 * sizeof *c);
        return 1;
    }
    const chipcell *c0 = cell[first[best]], *c1 = cell[first[best] + 1];
    double t = f + 1 - first[best]; /* position of th from c0, in bins */
    for (int i = 0; i < 3; i++)
        c[i] = c0->c[i] + t * (c1->c[i] - c0->c[i]);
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
    double first = floor(x0) + 1, last = floor(x1);
    if (last - first >= m->bins)
        first = last - m->bins + 1;
    for (double x = first; x <= last; x += 1) {
        double f = (x - x0) / (x1 - x0), c[3];
        long b = ((long)x % m->bins + m->bins) % m->bins;
        for (int i = 0; i < 3; i++)
            c[i] = c0[i] + f * (c1[i] - c0[i]);
        chipcell *cell = &row[b];
        if (cell->stamp != -INFINITY) {
            double d[3] = {c[0] - cell->c[0], c[1] - cell->c[1],
                           c[2] - cell->c[2]};
            if (dot3(d, m->ub[b]) <= 0)
                continue;
        }
        memcpy(cell->c, c, sizeof cell->c);
        cell->stamp = phi0 + f * (phi1 - phi0);
    }
}

//---- material removal ----

static void ring_push(fm_mill *m, const double *tip, const double *axis,
                      double phi)
{
    if (m->ring_len == m->ring_cap) {
        // grow and unwrap; only when the lag spans more steps than fit
        int cap = 2 * m->ring_cap;
        pastpose *r = malloc(sizeof *r * (size_t)cap);
        if (!r)
            return; // keep the old ring: the oldest pose is cut early
        for (int i = 0; i < m->ring_len; i++)
            r[i] = m->ring[(m->ring_head + i) % m->ring_cap];
        free(m->ring);
        m->ring = r;
        m->ring_cap = cap;
        m->ring_head = 0;
    }
    pastpose *p = &m->ring[(m->ring_head + m->ring_len) % m->ring_cap];
    memcpy(p->tip, tip, sizeof p->tip);
    memcpy(p->axis, axis, sizeof p->axis);
    p->phi = phi;
    m->ring_len++;
}

// cut the swept hull from the last cut pose to ring entry k (relative to
// the head), dropping the entries up to it
static void cut_to(fm_mill *m, int k)
{
    const pastpose *p = &m->ring[(m->ring_head + k) % m->ring_cap];
    fm_cyl b = {{p->tip[0], p->tip[1], p->tip[2]},
                {p->axis[0], p->axis[1], p->axis[2]},
                m->radius, m->cfg.tool.flute_len};
    if (!m->have_cut) {
        m->last_cut = b;
        m->have_cut = 1;
    }
    fm_stock_cut(m->stock, &m->last_cut, &b);
    m->last_cut = b;
    m->cuts++;
    m->ring_head = (m->ring_head + k + 1) % m->ring_cap;
    m->ring_len -= k + 1;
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

void fm_mill_finish(fm_mill *m)
{
    if (m->ring_len > 0)
        cut_to(m, m->ring_len - 1);
}

//---- the step ----

// range [s0, s1] of heights along the axis where a slice disc can meet
// the stock box (the disc's own extent plus a margin in which the chip
// memory fills before the first contact); 0 if none
static int active_range(const fm_mill *m, const double *tip,
                        const double *a, double *s0, double *s1)
{
    double lo = 0, hi = m->cfg.tool.flute_len;
    // across the axis the chip memory must fill before the first contact;
    // along it a slice above the material never cuts
    double side = 1e-3, along = 2 * m->cfg.dz;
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

void fm_mill_step(fm_mill *m, const double pose[12], double phi,
                  fm_mill_out *out)
{
    const double *tip = pose;
    double xt[3] = {pose[3], pose[6], pose[9]};
    double yt[3] = {pose[4], pose[7], pose[10]};
    double a[3] = {pose[5], pose[8], pose[11]};
    const double R = m->radius, dz = m->cfg.dz, s = m->cfg.dir;
    const double *kc = m->cfg.mat.kc, *ke = m->ke_dz;
    memset(out, 0, sizeof *out);
    if (!m->have_ref)
        set_reference(m, xt, yt);
    // rotation of the tool frame about its axis since the reference
    double delta = atan2(dot3(xt, m->yref), dot3(xt, m->xref));
    double s0, s1;
    int k0 = 0, k1 = -1;
    if (active_range(m, tip, a, &s0, &s1)) {
        k0 = (int)floor(s0 / dz);
        k1 = (int)floor(s1 / dz);
        if (k0 < 0)
            k0 = 0;
        if (k1 > m->ns - 1)
            k1 = m->ns - 1;
    }
    for (int j = 0; j < m->cfg.tool.teeth; j++) {
        double a0 = phi + j * m->pitch, z0 = (k0 + 0.5) * dz;
        double psi = s * (a0 - m->kbeta * z0);
        double cp = cos(psi), sp = sin(psi);
        int cutting = 0;
        for (int k = k0; k <= k1; k++) {
            double z = (k + 0.5) * dz, th = a0 - m->kbeta * z + s * delta;
            double psi_dbg = atan2(cp, sp);
            double u[3], c[3], cm[3];
            for (int i = 0; i < 3; i++) {
                u[i] = cp * xt[i] + sp * yt[i];
                c[i] = tip[i] + z * a[i];
            }
            chipcell *row = m->mem + (size_t)k * m->bins;
            double hmem = R;
            if (chip_read(m, row, th, phi, cm)) {
                double d[3] = {c[0] - cm[0], c[1] - cm[1], c[2] - cm[2]};
                hmem = fmin(dot3(d, u), R);
            }
            if (m->have_prev) {
                double th0 = m->prev_phi + j * m->pitch - m->kbeta * z +
                             s * m->prev_delta;
                double c0[3];
                for (int i = 0; i < 3; i++)
                    c0[i] = m->prev_tip[i] + z * m->prev_axis[i];
                chip_write(m, row, th0, th, c0, c, m->prev_phi, phi);
            }
            // next slice's edge direction: rotate by the helix lag
            double cn = cp * m->cos_dk - sp * m->sin_dk;
            sp = sp * m->cos_dk + cp * m->sin_dk;
            m->slices++;
            if (hmem <= 0) {
                cp = cn;
                continue;
            }
            double e[3] = {c[0] + R * u[0], c[1] + R * u[1], c[2] + R * u[2]};
            double mu[3] = {-u[0], -u[1], -u[2]};
            double h = fm_stock_material_along(m->stock, e, mu, hmem);
            if (getenv("FM_DBG_SLICE") && m->steps == atol(getenv("FM_DBG_SLICE")) && h != hmem)
                fprintf(stderr, "j %d k %d psi %.3f hmem %.6g h %.6g E %.5f %.5f %.5f u %.4f %.4f\n", j, k,
                        fmod(psi_dbg, 2 * M_PI) * 180 / M_PI, hmem * 1e3, h * 1e3, e[0]*1e3, e[1]*1e3, e[2]*1e3, u[0], u[1]);
            if (h > 0) {
                double tt[3], df[3], r[3], mom[3];
                double ft = kc[0] * h * dz + ke[0] * dz;
                double fr = kc[1] * h * dz + ke[1] * dz;
                double fa = kc[2] * h * dz + ke[2] * dz;
                // the edge moves along t = dir (axis x u)
                cross3(a, u, tt);
                for (int i = 0; i < 3; i++) {
                    double ti = s * tt[i];
                    df[i] = -ft * ti - fr * u[i] - fa * a[i];
                    r[i] = z * a[i] + R * u[i];
                    out->force[i] += df[i];
                }
                cross3(r, df, mom);
                for (int i = 0; i < 3; i++)
                    out->moment[i] += mom[i];
                if (h > out->h_max)
                    out->h_max = h;
                cutting = 1;
            }
            cp = cn;
        }
        out->engaged += cutting;
    }
    memcpy(m->prev_tip, tip, sizeof m->prev_tip);
    memcpy(m->prev_axis, a, sizeof m->prev_axis);
    m->prev_phi = phi;
    m->prev_delta = delta;
    m->have_prev = 1;
    ring_push(m, tip, a, phi);
    m->steps++;
    if (m->steps % m->cfg.removal_every == 0)
        remove_behind(m, phi);
}
