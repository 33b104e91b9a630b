/* job.h: a milling job (docs/job-format.md) and its tool path.
 *
 * The job file is YAML with lengths in mm, angles in degrees and feeds in
 * mm/min; everything here is SI (m, rad, m/s).  The robot simulation adds
 * its own sections (robot:, controller:, compensation:) and reuses this
 * reader for the rest.
 */
#ifndef FM_JOB_H
#define FM_JOB_H

#include <stdio.h>

#include "mill/mill.h"

//---- tool path ----

/* a straight move of the tool tip centre, stock frame */
typedef struct fm_move {
    double to[3];  /* m */
    double speed;  /* m/s */
    int rapid;     /* G0: not meant to cut */
    int line, col; /* where it was defined (job or G-code file) */
} fm_move;

typedef struct fm_path {
    double start[3];
    fm_move *move;
    int n, cap;
} fm_path;

void fm_path_free(fm_path *p);
int fm_path_add(fm_path *p, const fm_move *m, fm_error *err);
/* total duration, s */
double fm_path_duration(const fm_path *p);

/* walks a path in time; position at time t (t non-decreasing) */
typedef struct fm_path_cursor {
    const fm_path *p;
    int i;          /* current move */
    double t0;      /* start time of move i */
    double from[3]; /* start point of move i */
} fm_path_cursor;

void fm_path_cursor_init(fm_path_cursor *c, const fm_path *p);
void fm_path_at(fm_path_cursor *c, double t, double x[3]);

/* what a G-code program must agree with */
typedef struct fm_gcode_ctx {
    double rpm;          /* the job's spindle speed */
    int dir;             /* -1 M3, +1 M4 */
    double feed_default; /* m/s for G1 before any F */
    double rapid;        /* m/s for G0 */
} fm_gcode_ctx;

/* append the moves of a G-code file (the subset of docs/job-format.md)
 * to p, starting from p's current end point */
int fm_gcode_load(fm_path *p, const char *file, const fm_gcode_ctx *ctx,
                  fm_error *err);

//---- job ----

typedef struct fm_job {
    char file[512];
    char material_file[1024];
    char gcode_file[1024];
    fm_mill_cfg mill;         /* tool, material, direction, resolution   */
    double rpm;
    double feed_per_tooth;    /* m                                      */
    double rapid;             /* m/s                                    */
    double stock_lo[3], stock_hi[3], spacing; /* stock frame, m        */
    double placement[6];      /* stock frame in the world: m, rad (rpy) */
    double step;              /* spindle rotation per time step, rad    */
    double offset[3];         /* actual path = nominal + offset, m      */
    fm_path path;             /* nominal                                */
} fm_job;

/* read a job file; unknown top-level sections are errors unless listed
 * in extra (NULL-terminated, may be NULL): the robot simulation passes
 * "robot", "controller", "compensation" and reads those itself */
int fm_job_load(fm_job *j, const char *file, const char *const *extra,
                fm_error *err);
void fm_job_free(fm_job *j);

/* cut the volume the nominal path sweeps out of ideal (a copy of the
 * block): one exact sweep per move, what an ideally stiff machine leaves */
void fm_job_cut_ideal(const fm_job *j, fm_stock *ideal);

/* the spindle speed, rad/s, and the time step: simulation.step of
 * spindle rotation at that speed, s */
double fm_job_omega(const fm_job *j);
double fm_job_dt(const fm_job *j);

/* 1 if the tool with its tip at x (stock frame, axis +z) overlaps the
 * block: the ideal engagement, the gamma of the paper's eq. 8 */
int fm_job_in_matter(const fm_job *j, const double x[3]);

/* the tool pose (FM_TCP_POSE layout) at tip x: axis +z of the stock frame,
 * tooth 0 along +x at spindle angle 0 */
void fm_job_pose(const double x[3], double pose[12]);

#endif
