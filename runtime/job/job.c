/* job.c: the job file reader (docs/job-format.md) and the tool path */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/yamlin.h"
#include "job/job.h"

#define MM 1e-3
#define DEG (M_PI / 180)
#define MM_PER_MIN (1e-3 / 60)

//---- path ----

// release the moves
void fm_path_free(fm_path *p)
{
    free(p->move);
    p->move = NULL;
    p->n = p->cap = 0;
}

// append a move, growing the array
int fm_path_add(fm_path *p, const fm_move *m, fm_error *err)
{
    if (p->n == p->cap) {
        int cap = p->cap ? 2 * p->cap : 16;
        if (cap > 10000000) {
            fm_error_set(err, FM_BADINPUT, "tool path longer than 10^7 "
                         "moves");
            return FM_BADINPUT;
        }
        fm_move *v = realloc(p->move, sizeof *v * (size_t)cap);
        if (!v) {
            fm_error_set(err, FM_FAIL, "out of memory for the tool path");
            return FM_FAIL;
        }
        p->move = v;
        p->cap = cap;
    }
    p->move[p->n++] = *m;
    return 0;
}

// |a - b|
static double dist3(const double *a, const double *b)
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

// time to run every move at its speed
double fm_path_duration(const fm_path *p)
{
    double t = 0;
    const double *from = p->start;
    for (int i = 0; i < p->n; i++) {
        t += dist3(from, p->move[i].to) / p->move[i].speed;
        from = p->move[i].to;
    }
    return t;
}

// a cursor at the start of the path
void fm_path_cursor_init(fm_path_cursor *c, const fm_path *p)
{
    c->p = p;
    c->i = 0;
    c->t0 = 0;
    memcpy(c->from, p->start, sizeof c->from);
}

// the point at time t, advancing the cursor (t never decreases)
void fm_path_at(fm_path_cursor *c, double t, double x[3])
{
    const fm_path *p = c->p;
    while (c->i < p->n) {
        const fm_move *m = &p->move[c->i];
        double d = dist3(c->from, m->to), T = d / m->speed;
        if (t <= c->t0 + T) {
            double f = T > 0 ? (t - c->t0) / T : 1;
            if (f < 0)
                f = 0;
            for (int k = 0; k < 3; k++)
                x[k] = c->from[k] + f * (m->to[k] - c->from[k]);
            return;
        }
        c->t0 += T;
        memcpy(c->from, m->to, sizeof c->from);
        c->i++;
    }
    memcpy(x, c->from, 3 * sizeof *x);
}

// 3-axis pose: identity rotation at x
void fm_job_pose(const double x[3], double pose[12])
{
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(pose, x, 3 * sizeof *pose);
    memcpy(pose + 3, eye, sizeof eye);
}

//---- job file ----

static const char *const job_keys[] = {
    "tool", "material", "spindle", "feed_per_tooth", "rapid", "stock",
    "path", "simulation", NULL};
static const char *const tool_keys[] = {"diameter", "teeth", "helix",
                                        "flute_length", NULL};
static const char *const spindle_keys[] = {"rpm", "direction", NULL};
static const char *const stock_keys[] = {"min", "max", "spacing",
                                         "placement", NULL};
static const char *const placement_keys[] = {"position", "rpy", NULL};
static const char *const path_keys[] = {"start", "moves", "gcode", NULL};
static const char *const move_keys[] = {"to", "feed", "rapid", NULL};
static const char *const sim_keys[] = {"step", "slice", "bins",
                                       "removal_every", "offset", NULL};

// a required number in [lo, hi], times scale
static int need_num(fm_ydoc *d, yaml_node_t *map, const char *key,
                    double lo, double hi, double scale, double *out,
                    fm_error *err)
{
    yaml_node_t *n = fm_ymap_need(d, map, key, err);
    if (!n || fm_ynum_range(d, n, lo, hi, out, err))
        return fm_error_code(err);
    *out *= scale;
    return 0;
}

// an optional number: leaves *out alone when the key is absent
static int opt_num(fm_ydoc *d, yaml_node_t *map, const char *key,
                   double lo, double hi, double scale, double *out,
                   fm_error *err)
{
    yaml_node_t *n = fm_ymap_get(d, map, key);
    if (!n)
        return 0;
    if (fm_ynum_range(d, n, lo, hi, out, err))
        return fm_error_code(err);
    *out *= scale;
    return 0;
}

// a list of 3 lengths in mm
static int read_point(fm_ydoc *d, yaml_node_t *n, double out[3],
                      fm_error *err)
{
    if (fm_yvec(d, n, out, 3, err))
        return fm_error_code(err);
    for (int k = 0; k < 3; k++) {
        if (fabs(out[k]) > 1e6)
            return fm_yerr(d, n, err, "coordinate %g mm is beyond 1 km",
                           out[k]);
        out[k] *= MM;
    }
    return 0;
}

// tool: diameter, teeth, helix, flute length
static int read_tool(fm_ydoc *d, yaml_node_t *n, fm_tool *t, fm_error *err)
{
    long teeth;
    yaml_node_t *v;
    if (fm_ymap_check(d, n, tool_keys, err) ||
        need_num(d, n, "diameter", 0.01, 500, MM, &t->diameter, err) ||
        !(v = fm_ymap_need(d, n, "teeth", err)) ||
        fm_yint(d, v, 1, 64, &teeth, err) ||
        need_num(d, n, "helix", 0, 75, DEG, &t->helix, err) ||
        need_num(d, n, "flute_length", 0.01, 500, MM, &t->flute_len, err))
        return fm_error_code(err);
    t->teeth = (int)teeth;
    return 0;
}

// spindle: rpm and M3/M4
static int read_spindle(fm_ydoc *d, yaml_node_t *n, fm_job *j, fm_error *err)
{
    static const char *const dirs[] = {"M3", "M4", NULL};
    yaml_node_t *v;
    int which;
    if (fm_ymap_check(d, n, spindle_keys, err) ||
        need_num(d, n, "rpm", 1, 200000, 1, &j->rpm, err) ||
        !(v = fm_ymap_need(d, n, "direction", err)) ||
        fm_yenum(d, v, dirs, &which, err))
        return fm_error_code(err);
    j->mill.dir = which == 0 ? -1 : 1;
    return 0;
}

// stock: block corners, dexel spacing, placement
static int read_stock(fm_ydoc *d, yaml_node_t *n, fm_job *j, fm_error *err)
{
    yaml_node_t *v;
    if (fm_ymap_check(d, n, stock_keys, err) ||
        !(v = fm_ymap_need(d, n, "min", err)) ||
        read_point(d, v, j->stock_lo, err) ||
        !(v = fm_ymap_need(d, n, "max", err)) ||
        read_point(d, v, j->stock_hi, err))
        return fm_error_code(err);
    for (int k = 0; k < 3; k++)
        if (!(j->stock_hi[k] > j->stock_lo[k]))
            return fm_yerr(d, v, err, "stock max must exceed min on every "
                           "axis (axis %c)", "xyz"[k]);
    if (need_num(d, n, "spacing", 0.001, 100, MM, &j->spacing, err))
        return fm_error_code(err);
    yaml_node_t *pl = fm_ymap_get(d, n, "placement");
    if (pl) {
        if (fm_ymap_check(d, pl, placement_keys, err))
            return fm_error_code(err);
        if ((v = fm_ymap_get(d, pl, "position")) &&
            read_point(d, v, j->placement, err))
            return fm_error_code(err);
        if ((v = fm_ymap_get(d, pl, "rpy"))) {
            if (fm_yvec(d, v, j->placement + 3, 3, err))
                return fm_error_code(err);
            for (int k = 3; k < 6; k++)
                j->placement[k] *= DEG;
        }
    }
    return 0;
}

// path.moves: inline waypoints
static int read_moves(fm_ydoc *d, yaml_node_t *n, fm_job *j, fm_error *err)
{
    if (!fm_yis_seq(n))
        return fm_yerr(d, n, err, "'moves' must be a list of "
                       "{to: [x, y, z], feed: mm/min | rapid: true}");
    double cut = j->feed_per_tooth * j->mill.tool.teeth * j->rpm / 60;
    for (int i = 0; i < fm_yseq_len(n); i++) {
        yaml_node_t *mv = fm_yseq_at(d, n, i), *v;
        fm_move m = {.speed = cut, .line = fm_yline(mv), .col = fm_ycol(mv)};
        if (fm_ymap_check(d, mv, move_keys, err) ||
            !(v = fm_ymap_need(d, mv, "to", err)) ||
            read_point(d, v, m.to, err) ||
            opt_num(d, mv, "feed", 0.001, 1e6, MM_PER_MIN, &m.speed, err))
            return fm_error_code(err);
        if ((v = fm_ymap_get(d, mv, "rapid"))) {
            if (fm_ybool(d, v, &m.rapid, err))
                return fm_error_code(err);
            if (m.rapid && fm_ymap_get(d, mv, "feed"))
                return fm_yerr(d, v, err, "a rapid move has no feed");
            if (m.rapid)
                m.speed = j->rapid;
        }
        if (fm_path_add(&j->path, &m, err))
            return fm_error_code(err);
    }
    return 0;
}

// path: start, inline moves, then the G-code program
static int read_path(fm_ydoc *d, yaml_node_t *n, fm_job *j, fm_error *err)
{
    yaml_node_t *v, *moves, *gcode;
    if (fm_ymap_check(d, n, path_keys, err) ||
        !(v = fm_ymap_need(d, n, "start", err)) ||
        read_point(d, v, j->path.start, err))
        return fm_error_code(err);
    moves = fm_ymap_get(d, n, "moves");
    gcode = fm_ymap_get(d, n, "gcode");
    if (!moves && !gcode)
        return fm_yerr(d, n, err, "the path needs 'moves', 'gcode' or both");
    if (moves && read_moves(d, moves, j, err))
        return fm_error_code(err);
    if (gcode) {
        char rel[512];
        if (fm_ystr(d, gcode, rel, sizeof rel, err))
            return fm_error_code(err);
        if (fm_ypath_rel(d, rel, j->gcode_file, sizeof j->gcode_file))
            return fm_yerr(d, gcode, err, "path too long");
        fm_gcode_ctx ctx = {
            .rpm = j->rpm, .dir = j->mill.dir,
            .feed_default = j->feed_per_tooth * j->mill.tool.teeth *
                            j->rpm / 60,
            .rapid = j->rapid};
        if (fm_gcode_load(&j->path, j->gcode_file, &ctx, err))
            return fm_error_code(err);
    }
    if (j->path.n == 0)
        return fm_yerr(d, n, err, "the path has no move");
    return 0;
}

// simulation: resolution and the what-if offset
static int read_sim(fm_ydoc *d, yaml_node_t *n, fm_job *j, fm_error *err)
{
    yaml_node_t *v;
    long l;
    if (fm_ymap_check(d, n, sim_keys, err) ||
        opt_num(d, n, "step", 0.01, 90, DEG, &j->step, err) ||
        opt_num(d, n, "slice", 0.001, 10, MM, &j->mill.dz, err))
        return fm_error_code(err);
    if ((v = fm_ymap_get(d, n, "bins"))) {
        if (fm_yint(d, v, 8, 100000, &l, err))
            return fm_error_code(err);
        j->mill.bins = (int)l;
    }
    if ((v = fm_ymap_get(d, n, "removal_every"))) {
        if (fm_yint(d, v, 1, 100000, &l, err))
            return fm_error_code(err);
        j->mill.removal_every = (int)l;
    }
    if ((v = fm_ymap_get(d, n, "offset")) && read_point(d, v, j->offset, err))
        return fm_error_code(err);
    return 0;
}

// top-level keys: ours, plus the sections another reader owns
static int check_top(fm_ydoc *d, yaml_node_t *root, const char *const *extra,
                     fm_error *err)
{
    const char *keys[32];
    int n = 0;
    for (int i = 0; job_keys[i]; i++)
        keys[n++] = job_keys[i];
    for (int i = 0; extra && extra[i] && n < 31; i++)
        keys[n++] = extra[i];
    keys[n] = NULL;
    return fm_ymap_check(d, root, keys, err);
}

// read a job: its sections in the order that later ones depend on
int fm_job_load(fm_job *j, const char *file, const char *const *extra,
                fm_error *err)
{
    fm_ydoc d;
    memset(j, 0, sizeof *j);
    snprintf(j->file, sizeof j->file, "%s", file);
    fm_mill_cfg_defaults(&j->mill);
    j->step = 1 * DEG;
    j->rapid = 5000 * MM_PER_MIN;
    if (fm_ydoc_load(&d, file, err))
        return fm_error_code(err);
    yaml_node_t *root = fm_ydoc_root(&d), *n;
    int rc = FM_BADINPUT;
    if (check_top(&d, root, extra, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "tool", err)) ||
        read_tool(&d, n, &j->mill.tool, err))
        goto done;
    // the material file is relative to the job file
    char rel[512];
    if (!(n = fm_ymap_need(&d, root, "material", err)) ||
        fm_ystr(&d, n, rel, sizeof rel, err))
        goto done;
    if (fm_ypath_rel(&d, rel, j->material_file, sizeof j->material_file)) {
        fm_yerr(&d, n, err, "path too long");
        goto done;
    }
    if (fm_material_load(&j->mill.mat, j->material_file, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "spindle", err)) ||
        read_spindle(&d, n, j, err) ||
        need_num(&d, root, "feed_per_tooth", 1e-4, 10, MM,
                 &j->feed_per_tooth, err) ||
        opt_num(&d, root, "rapid", 1, 1e6, MM_PER_MIN, &j->rapid, err))
        goto done;
    if ((n = fm_ymap_get(&d, root, "simulation")) && read_sim(&d, n, j, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "stock", err)) ||
        read_stock(&d, n, j, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "path", err)) ||
        read_path(&d, n, j, err))
        goto done;
    if (j->mill.dz > j->mill.tool.flute_len) {
        fm_yerr(&d, fm_ymap_get(&d, root, "simulation"), err,
                "slice height exceeds the flute length");
        goto done;
    }
    rc = FM_OK;
done:
    fm_ydoc_free(&d);
    if (rc)
        fm_job_free(j);
    return rc ? fm_error_code(err) : FM_OK;
}

// release what the job owns
void fm_job_free(fm_job *j)
{
    fm_path_free(&j->path);
}

//---- the ideal workpiece ----

// the cutter of the job with its tip at x
static void cyl_at(const fm_job *j, const double *x, fm_cyl *c)
{
    memcpy(c->tip, x, sizeof c->tip);
    c->axis[0] = 0, c->axis[1] = 0, c->axis[2] = 1;
    c->r = j->mill.tool.diameter / 2;
    c->len = j->mill.tool.flute_len;
}

// the block minus the volume the nominal path sweeps: one exact sweep per
// move
void fm_job_cut_ideal(const fm_job *j, fm_stock *ideal)
{
    fm_cyl a, b;
    cyl_at(j, j->path.start, &a);
    for (int i = 0; i < j->path.n; i++) {
        cyl_at(j, j->path.move[i].to, &b);
        fm_stock_cut(ideal, &a, &b);
        a = b;
    }
}

// the tool's disc against the block's rectangle, its flutes against the
// block's height
int fm_job_in_matter(const fm_job *j, const double x[3])
{
    const double *lo = j->stock_lo, *hi = j->stock_hi;
    double r = j->mill.tool.diameter / 2;
    if (x[2] >= hi[2] || x[2] + j->mill.tool.flute_len <= lo[2])
        return 0;
    double dx = fmax(0, fmax(lo[0] - x[0], x[0] - hi[0]));
    double dy = fmax(0, fmax(lo[1] - x[1], x[1] - hi[1]));
    return dx * dx + dy * dy < r * r;
}

double fm_job_omega(const fm_job *j) { return j->rpm * 2 * M_PI / 60; }

double fm_job_dt(const fm_job *j) { return j->step / fm_job_omega(j); }
