/* compjob.c: a job's compensation settings (its `compensation:` section).
 *
 * A job states how it is best compensated, so that `flexmill compensate
 * JOB.yaml` needs no options; the command line still overrides each
 * setting.  Units as on the command line: µm for the threshold, mm for
 * lengths and bounds, mm/s for velocity bounds.
 */
#include <string.h>

#include "base/yamlin.h"
#include "comp/comp.h"

static const char *const keys[] = {
    "stages",    "method",     "threshold",   "max_insert", "min_spacing",
    "max_mirror", "max_reposition", "stall",  "max_iter",   "opt_nodes",
    "edge_weight", "rejoin",   "bound_pos",   "bound_vel",  "margin",
    "opt_vel",   "opt_time",   "cost",       "vel_weight", NULL};

// an integer setting in [lo, hi]
static int int_key(fm_ydoc *d, yaml_node_t *n, const char *key, long lo,
                   long hi, int *out, fm_error *err)
{
    yaml_node_t *v = fm_ymap_get(d, n, key);
    long x;
    if (!v)
        return FM_OK;
    if (fm_yint(d, v, lo, hi, &x, err))
        return FM_BADINPUT;
    *out = (int)x;
    return FM_OK;
}

// a number in [lo, hi], times scale into out
static int num_key(fm_ydoc *d, yaml_node_t *n, const char *key, double lo,
                   double hi, double scale, double *out, fm_error *err)
{
    yaml_node_t *v = fm_ymap_get(d, n, key);
    double x;
    if (!v)
        return FM_OK;
    if (fm_ynum_range(d, v, lo, hi, &x, err))
        return FM_BADINPUT;
    *out = x * scale;
    return FM_OK;
}

// stages: [mirror, reposition, insert, optimise], any subset in any order
static int read_stages(fm_ydoc *d, yaml_node_t *n, fm_comp_cfg *c,
                       fm_error *err)
{
    static const char *const names[] = {"mirror", "reposition", "insert",
                                        "optimise", NULL};
    if (!fm_yis_seq(n))
        return fm_yerr(d, n, err, "stages: a list of mirror, reposition, "
                       "insert, optimise");
    int *on[4] = {&c->mirror, &c->reposition, &c->insert, &c->optimize};
    for (int k = 0; k < 4; k++)
        *on[k] = 0;
    for (int i = 0; i < fm_yseq_len(n); i++) {
        int k;
        if (fm_yenum(d, fm_yseq_at(d, n, i), names, &k, err))
            return FM_BADINPUT;
        *on[k] = 1;
    }
    return FM_OK;
}

int fm_comp_cfg_from_job(fm_comp_cfg *c, const char *file, fm_error *err)
{
    fm_ydoc d;
    int rc = fm_ydoc_load(&d, file, err);
    if (rc != FM_OK)
        return rc;
    yaml_node_t *root = fm_ydoc_root(&d);
    yaml_node_t *n = fm_ymap_get(&d, root, "compensation"), *v;
    static const char *const methods[] = {"lbfgs", "gauss-newton", NULL};
    static const char *const costs[] = {"tcp", "workpiece", NULL};
    int method, cost;
    rc = FM_OK;
    if (!n) {
        // no section: the defaults
    } else if (!fm_yis_map(n)) {
        rc = fm_yerr(&d, n, err, "compensation: a map of settings");
    } else if (fm_ymap_check(&d, n, keys, err) ||
               ((v = fm_ymap_get(&d, n, "stages")) &&
                read_stages(&d, v, c, err)) ||
               ((v = fm_ymap_get(&d, n, "method")) &&
                fm_yenum(&d, v, methods, &method, err)) ||
               num_key(&d, n, "threshold", 0, 1e6, 1e-6, &c->threshold,
                       err) ||
               int_key(&d, n, "max_insert", 0, 10000, &c->max_insert, err) ||
               num_key(&d, n, "min_spacing", 0, 1e4, 1e-3, &c->min_spacing,
                       err) ||
               int_key(&d, n, "max_mirror", 0, 1000, &c->max_mirror, err) ||
               int_key(&d, n, "max_reposition", 0, 1000, &c->max_reposition,
                       err) ||
               num_key(&d, n, "stall", 0, 0.999, 1, &c->stall, err) ||
               int_key(&d, n, "max_iter", 0, 1000, &c->max_iter, err) ||
               int_key(&d, n, "opt_nodes", 0, 100000, &c->opt_nodes, err) ||
               num_key(&d, n, "edge_weight", 1e-6, 1e5, 1, &c->edge_weight,
                       err) ||
               num_key(&d, n, "rejoin", 0, 0.999, 1, &c->rejoin, err) ||
               num_key(&d, n, "bound_pos", 1e-6, 1e3, 1e-3, &c->bound_pos,
                       err) ||
               num_key(&d, n, "bound_vel", 1e-6, 1e5, 1e-3, &c->bound_vel,
                       err) ||
               num_key(&d, n, "margin", 0, 1e4, 1e-3, &c->margin, err) ||
               ((v = fm_ymap_get(&d, n, "opt_vel")) &&
                fm_ybool(&d, v, &c->opt_vel, err)) ||
               ((v = fm_ymap_get(&d, n, "opt_time")) &&
                fm_ybool(&d, v, &c->opt_time, err)) ||
               ((v = fm_ymap_get(&d, n, "cost")) &&
                fm_yenum(&d, v, costs, &cost, err)) ||
               num_key(&d, n, "vel_weight", 0, 1e5, 1, &c->vel_weight,
                       err)) {
        rc = FM_BADINPUT;
    } else {
        if (fm_ymap_get(&d, n, "method"))
            c->method = method ? FM_COMP_GAUSS_NEWTON : FM_COMP_LBFGS;
        if (fm_ymap_get(&d, n, "cost"))
            c->cost = cost ? FM_COST_WORKPIECE : FM_COST_TCP;
    }
    fm_ydoc_free(&d);
    return rc;
}
