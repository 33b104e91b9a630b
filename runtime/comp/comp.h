/* comp.h: trajectory compensation (paper sections 3 and 4).
 *
 * Repeated coupled simulations (sim/) correct the nodes of the path sent
 * to the robot so that the simulated TCP follows the job's ideal path
 * while the tool is in matter:
 *   1. mirroring: each node moves by minus the TCP error at its time;
 *   2. repositioning: each node that bounds a section in matter moves by
 *      minus the mean error over its section, until the gain stalls;
 *   3. insertion: while the largest error in matter is above a threshold,
 *      a node is inserted where it is largest in each section above it,
 *      then the nodes are mirrored again (rounds, until the gain stalls);
 *   4. optimisation of eq. 8, sum over the steps in matter of
 *      |p_TCP - p_ideal|^2, over the positions and velocities of the
 *      machining nodes, bounded by the log-barrier transform of eq. 9,
 *      with NLopt's L-BFGS (the paper) or Gauss-Newton steps built from
 *      the same finite-difference sensitivities.
 * A stage's result is kept only if it lowers the cost: the output is
 * never worse than the input.  Simulations of one stage run in parallel,
 * one fm_simrun per thread; each is a pure function of the nodes.
 */
#ifndef FM_COMP_H
#define FM_COMP_H

#include "sim/simjob.h"
#include "traj/traj.h"

#ifdef __cplusplus
extern "C" {
#endif

enum fm_comp_method { FM_COMP_LBFGS, FM_COMP_GAUSS_NEWTON };

/* what the stages minimise: eq. 8 (the TCP error in matter), or the
 * workpiece cost of the paper's perspectives: eq. 11's dexel deviations
 * of the simulated workpiece from the ideal one, sum of squares, plus
 * vel_weight times the sum over the steps in matter of gamma |v_TCP -
 * v_t|^2 */
enum fm_comp_cost { FM_COST_TCP, FM_COST_WORKPIECE };

typedef struct fm_comp_cfg {
    int mirror, reposition, insert, optimize; /* stages on (1) or off     */
    int max_reposition;    /* repositioning iterations per round          */
    double stall;          /* relative gain below which repositioning ends */
    double threshold;      /* insertion: target max |error| in matter, m  */
    int max_insert;        /* nodes insertion may add                     */
    double min_spacing;    /* insertion keeps nodes this far apart (path
                              length, m; 0: a quarter of the tool
                              diameter)                                   */
    int max_mirror;        /* mirroring rounds after each insertion round */
    enum fm_comp_method method;
    enum fm_comp_cost cost;
    double vel_weight;     /* the workpiece cost's velocity weight, s^2   */
    int max_iter;          /* optimisation iterations (gradients)         */
    int opt_nodes;         /* design nodes: the opt_nodes with the largest
                              error in their sections (0: every node that
                              bounds a section in matter)                 */
    int opt_vel;           /* 1: their velocities too; 0: positions only  */
    int opt_time;          /* 1: their time codes too (within a quarter of
                              the gaps to their neighbours)               */
    double fd_time;        /* finite-difference step of a time code, s    */
    double bound_pos;      /* eq. 9 bounds: +- around the start, m        */
    double bound_vel;      /* m/s                                         */
    double fd_pos, fd_vel; /* finite-difference steps, m and m/s          */
    double rejoin;         /* a perturbed run stops when its error stays
                              within rejoin x its largest difference from
                              the base run (0: runs to the end)           */
    double margin;         /* entry/exit nodes this far from the edge, m;
                              0: the tool radius                          */
    double edge_weight;    /* gamma of eq. 8 within margin of the entry
                              and the exit (1: the paper's)               */
    int threads;           /* parallel simulations; 0: the cores          */
} fm_comp_cfg;

void fm_comp_cfg_defaults(fm_comp_cfg *c);
/* the settings of a job's `compensation:` section (compjob.c; units as
 * the command line's: um, mm, mm/s) over *c; none, *c unchanged.
 * FM_BADINPUT and file:line:col for a bad key or value */
int fm_comp_cfg_from_job(fm_comp_cfg *c, const char *file, fm_error *err);
/* FM_BADINPUT and a message for a value out of range */
int fm_comp_cfg_check(const fm_comp_cfg *c, fm_error *err);

/* the machining error of one simulation */
typedef struct fm_comp_eval {
    double cost;           /* eq. 8 (or the workpiece cost), m^2          */
    double cost_wp;        /* the workpiece cost's dexel part, m^2 (0 for
                              eq. 8)                                      */
    fm_stat dev_n, dev_3d; /* in matter                                   */
    double surf_rms, surf_max; /* dexel surface error of the workpiece, m */
} fm_comp_eval;

typedef struct fm_comp_stage {
    char name[16];
    fm_comp_eval eval;     /* of the stage's result                       */
    int nodes;
    long sims;             /* simulations the stage ran                   */
    double secs;
    int accepted;          /* 0: it did not improve; its input kept       */
} fm_comp_stage;

/* one point of the cost history (Fig. 4b/7b) */
typedef struct fm_comp_hist {
    int stage;             /* index into fm_comp_result.stage             */
    double cost;
} fm_comp_hist;

typedef struct fm_comp_result {
    fm_comp_stage stage[6];/* initial, mirror, reposition, insert, optimise */
    int nstage;
    fm_comp_hist *hist;    /* every simulation's cost, in order (owned)    */
    int nhist, caphist;
    int nodes_initial, nodes_added;
    long sims;
    /* stage 4's perturbed runs: the steps they ran from their checkpoints
     * to where they rejoined the base run, and the steps full runs would
     * have taken (what the windows save) */
    long fd_steps, fd_steps_full;
    double secs;
    fm_traj initial;       /* the nodes before compensation (owned)        */
    fm_traj repositioned;  /* after stages 1-3 (owned)                     */
} fm_comp_result;

/* compensate sj on model m (params: nparam, e.g. fm_simrun's); out
 * receives the compensated nodes */
int fm_comp_run(const fm_simjob *sj, const fm_model *m, const double *param,
                const fm_comp_cfg *cfg, fm_traj *out, fm_comp_result *res,
                const fm_progress *progress, fm_error *err);
void fm_comp_result_free(fm_comp_result *res);

/* evaluate nodes: one simulation (what --evaluate-on replays) */
int fm_comp_evaluate(const fm_simjob *sj, const fm_model *m,
                     const double *param, const fm_traj *nodes,
                     fm_comp_eval *ev, fm_error *err);

/* stage 4's cost as a function of its design values, for checks
 * (tests/test_comp.c).  Simulates nodes once to choose the variables as
 * stage 4 does: for each node that bounds a section in matter and each
 * task axis a, the pair (p[a], v[a]).  *nv receives their count (at most
 * 6 nodes->n), x0 (may be NULL; room for 6 nodes->n) the nodes' values.
 * Then eq. 8's cost at the nx points x (nx x nv, row-major) into f, in one
 * parallel batch, and, if g, stage 4's forward-difference gradient at
 * x[0] (steps cfg->fd_pos, fd_vel).  nx = 0: the variables only. */
int fm_comp_cost(const fm_simjob *sj, const fm_model *m, const double *param,
                 const fm_comp_cfg *cfg, const fm_traj *nodes, int *nv,
                 double *x0, const double *x, int nx, double *f, double *g,
                 fm_error *err);

/* eq. 9: y = ln(x - lo) - ln(hi - x), and its inverse and derivative */
double fm_barrier(double x, double lo, double hi);
double fm_barrier_inv(double y, double lo, double hi);
double fm_barrier_inv_d(double y, double lo, double hi); /* dx/dy */

#ifdef __cplusplus
}
#endif

#endif
