/* traj.h: the tool-centre-point trajectory as Hermite nodes (paper §3,
 * eq. 7; docs/trajectory.md).
 *
 * A node H_i is a time, a TCP pose (position p, orientation R whose z axis
 * is the tool axis) and its velocity (v, w), all in the robot base frame,
 * SI units.  Between nodes i and i+1 the position is the cubic Hermite of
 * (p_i, v_i, p_i+1, v_i+1) and the orientation is
 *   R(t) = F exp(phi(s)),  s = (t - t_i) / (t_i+1 - t_i),
 * phi a cubic Hermite in rotation vectors with phi(0) = log(F^T R_i),
 * phi(1) = log(F^T R_i+1) and end tangents from the node angular
 * velocities through J_r^-1.  F, the frame of the segment, is R_i itself
 * unless node i carries its own frame (has_frame): fm_traj_insert sets it
 * so that a new node leaves the curve unchanged (on SO(3) the restriction
 * of R_i exp(cubic) to a sub-interval is not R_m exp(cubic) again).
 *
 * fm_traj is the model of the motion: build it once (fm_traj_from_path,
 * fm_traj_load, fm_traj_add_node), then sample it from any number of
 * threads.  Its node array is read-only for callers: edit it only through
 * the functions below, which keep the per-segment data in step.
 */
#ifndef FM_TRAJ_H
#define FM_TRAJ_H

#include <stdio.h>

#include "base/base.h"
#include "base/yamlin.h"
#include "job/job.h"

typedef struct fm_traj_node {
    double t;         /* s                                          */
    double p[3];      /* m, TCP position                            */
    double R[9];      /* row-major, z = tool axis                   */
    double v[3];      /* m/s                                        */
    double w[3];      /* rad/s, world (base) frame                  */
    int has_frame;    /* the next segment turns in frame[], not R   */
    double frame[9];  /* has_frame: that frame (row-major rotation) */
} fm_traj_node;

/* what a segment needs beyond its two nodes, derived from them */
typedef struct fm_traj_seg {
    double h;            /* t_i+1 - t_i                           */
    double F[9];         /* frame of the orientation cubic        */
    double phi0[3];      /* log(F^T R_i): 0 unless has_frame      */
    double dphi[3];      /* log(F^T R_i+1) - phi0                 */
    double m0[3], m1[3]; /* d phi / ds at s = 0 and s = 1         */
} fm_traj_seg;

typedef struct fm_traj {
    fm_traj_node *node; /* n, strictly increasing times (read-only) */
    fm_traj_seg *seg;   /* n - 1                                     */
    int n, cap;
} fm_traj;

/* one sample, world (base) frame, SI */
typedef struct fm_traj_pt {
    double p[3], pd[3], pdd[3]; /* m, m/s, m/s^2          */
    double R[9];
    double w[3], wd[3];         /* rad/s, rad/s^2         */
    int seg;                    /* t in segment seg; -1 before the first
                                   node, n - 1 after the last */
} fm_traj_pt;

/* The functions that fill an fm_traj (from_path, load, read, copy) take
 * an empty ({0}) or valid trajectory and replace it only on success; on
 * failure it is left as it was.  All return FM_OK or the error code. */

void fm_traj_free(fm_traj *tr);
int fm_traj_copy(fm_traj *dst, const fm_traj *src, fm_error *err);

/* append a node after the last one (finite values, later time, R and the
 * frame rotations within 1e-9) */
int fm_traj_add_node(fm_traj *tr, const fm_traj_node *nd, fm_error *err);
/* replace node i (same checks; its time stays between its neighbours') */
int fm_traj_set_node(fm_traj *tr, int i, const fm_traj_node *nd,
                     fm_error *err);
/* insert a node at time t (t_0 < t < t_n-1) on the current curve, which
 * the insertion leaves unchanged (to rounding); *index (may be NULL)
 * receives its index, or that of the node already at t */
int fm_traj_insert(fm_traj *tr, double t, int *index, fm_error *err);
/* a trajectory that can be sampled: at least 2 nodes */
int fm_traj_check(const fm_traj *tr, fm_error *err);

/* The sample at time t: p, R and their first two derivatives, exactly
 * (analytic).  O(log n), no allocation, tr is not modified.  Outside
 * [t_0, t_n-1] the TCP is held at rest at the end node: its pose, zero
 * velocities and accelerations (what a tool that stops there does;
 * trajectories from fm_traj_from_path start and end at rest, so the
 * samples are continuous there). */
void fm_traj_sample(const fm_traj *tr, double t, fm_traj_pt *out);

/* Nodes of a milling path run at its feeds with acceleration ramps.
 * path: stock frame, from t = 0; placement: the stock frame in the base
 * frame (xyz m, rpy rad, as fm_job.placement); R_tool: the TCP frame in
 * the stock frame, constant over the pass; accel: m/s^2 > 0.  The tool
 * stops at every corner; a move of length L at feed F accelerates at
 * accel over F^2/(2 accel), runs at F, then decelerates, or, when
 * L <= F^2/accel, accelerates to sqrt(accel L) and brakes at once. */
int fm_traj_from_path(fm_traj *out, const fm_path *path,
                      const double placement[6], const double R_tool[9],
                      double accel, fm_error *err);

/*---- node files (docs/trajectory.md): t s, p mm, R or rpy deg, v mm/s,
 * w deg/s, frame (R) ----*/

/* the nodes of a `nodes:` list of a loaded document (errors as
 * file:line:col) */
int fm_traj_read(fm_traj *out, fm_ydoc *d, yaml_node_t *list,
                 fm_error *err);
/* a node file: a mapping whose only key is `nodes` */
int fm_traj_load(fm_traj *out, const char *file, fm_error *err);
/* the `nodes:` section; numbers read back as the same doubles, so a
 * written and re-read trajectory gives bit-identical samples.  Write
 * errors show at fm_out_commit / fclose. */
void fm_traj_write(const fm_traj *tr, FILE *f);
/* a node file, replaced atomically */
int fm_traj_save(const fm_traj *tr, const char *file, fm_error *err);

#endif
