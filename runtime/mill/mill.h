/* mill.h: the milling process model: a flat-end mill cutting a dexel
 * workpiece with mechanistic forces (paper eq. 6).
 *
 * This module knows nothing about robots.  Per time step it takes the tool
 * pose and the spindle angle, returns the cutting force and removes the
 * material.  Model/data split: fm_mill_cfg (tool, material, resolution)
 * never changes during a run; fm_mill is the mutable state (stock, chip
 * memory, counters) of one run.
 *
 * Conventions (docs/milling.md has the sketch):
 *  - lengths in metres, angles in radians, forces in newtons (SI inside);
 *  - pose: 12 doubles as FM_TCP_POSE, tip centre p[3] then R[9] row-major;
 *    R's third column is the tool axis (tip towards shank), its first
 *    column the direction of tooth 0 at spindle angle 0;
 *  - spindle angle phi: the rotation of the spindle, increasing in time
 *    for either direction; dir = -1 (M3) turns clockwise seen from the
 *    spindle (about -axis), dir = +1 (M4) counter-clockwise;
 *  - tooth j at height z: phi_j(z) = phi + j 2pi/N - k_beta z,
 *    k_beta = 2 tan(beta) / D; its edge points along
 *    u = cos(dir phi_j) x_t + sin(dir phi_j) y_t;
 *  - forces are ON THE TOOL, in the stock frame:
 *    F = -F_t t - F_r u - F_a axis, t = the cutting-velocity direction.
 */
#ifndef FM_MILL_H
#define FM_MILL_H

#include "base/base.h"
#include "mill/stock.h"

//---- tool and material ----

typedef struct fm_tool {
    double diameter;  /* m */
    double helix;     /* rad, >= 0 */
    double flute_len; /* m: cutting edge length from the tip */
    int teeth;
} fm_tool;

/* check a tool; FM_BADINPUT and err when a value is out of range */
int fm_tool_check(const fm_tool *t, fm_error *err);

typedef struct fm_material {
    char name[128];
    char source[512];
    double kc[3];    /* Ktc, Krc, Kac: N/m^2 */
    double ke[3];    /* Kte, Kre, Kae: N/m, per unit of edge_per_ds ? ds : dz */
    int edge_per_ds; /* 1: per cutting-edge length ds = dz / cos(beta) */
    int stand_in;    /* 1: coefficients of a similar alloy */
} fm_material;

/* read a material YAML file (coefficients in N/mm^2 and N/mm, stored SI) */
int fm_material_load(fm_material *m, const char *path, fm_error *err);

/* edge coefficients per unit axial length dz for a given helix angle */
void fm_material_edge_dz(const fm_material *m, double helix, double ke_dz[3]);

//---- the process model ----

typedef struct fm_mill_cfg {
    fm_tool tool;
    fm_material mat;
    int dir;           /* -1 M3, +1 M4 */
    double dz;         /* slice height, m (n_s = ceil(flute_len / dz)) */
    int bins;          /* chip-memory angles per revolution */
    int removal_every; /* time steps between stock updates, >= 1 */
} fm_mill_cfg;

/* the defaults used by jobs: dz 0.1 mm, 180 bins, removal every 360 steps
 * (tool and material left untouched) */
void fm_mill_cfg_defaults(fm_mill_cfg *c);

/* what one step produced */
typedef struct fm_mill_out {
    double force[3];  /* on the tool, stock frame, N */
    double moment[3]; /* on the tool about the tip centre, N m */
    int engaged;      /* teeth with at least one cutting slice */
    double h_max;     /* thickest chip, m */
} fm_mill_out;

typedef struct fm_mill fm_mill;

/* a run on stock (borrowed: removal writes into it; the caller frees it
 * after fm_mill_free).  NULL and err on a bad configuration. */
fm_mill *fm_mill_new(const fm_mill_cfg *cfg, fm_stock *stock, fm_error *err);
void fm_mill_free(fm_mill *m);
/* a checkpoint: the same state on `stock`, which must be a copy
 * (fm_stock_copy) of src's stock at the same moment */
fm_mill *fm_mill_copy(const fm_mill *src, fm_stock *stock, fm_error *err);

/* one accepted time step at the tool pose and spindle angle phi (rad,
 * non-decreasing between calls); fills out.  The stock is cut behind the
 * teeth (see docs/milling.md): call fm_mill_finish at the end.  FM_FAIL
 * when out of memory: the removal ring could not grow (then the step is
 * not taken and nothing changed, out is zero), or the stock could not
 * (fm_stock_ok is 0, the stock misses part of a cut). */
int fm_mill_step(fm_mill *m, const double pose[12], double phi,
                 fm_mill_out *out);
/* the force fm_mill_step would return at this pose and angle (phi not
 * below the last step's), changing nothing: for the trial stages of an
 * integrator between two accepted steps.  Uses scratch space in m: one
 * fm_mill per thread. */
void fm_mill_probe(fm_mill *m, const double pose[12], double phi,
                   fm_mill_out *out);
/* remove the material still pending up to the last pose; FM_FAIL if the
 * stock ran out of memory on the way (or before) */
int fm_mill_finish(fm_mill *m);

/* counters */
long fm_mill_steps(const fm_mill *m);
long fm_mill_cuts(const fm_mill *m);     /* chords swept (fm_stock_cut_path) */
long fm_mill_slices(const fm_mill *m);   /* slice evaluations */
size_t fm_mill_bytes(const fm_mill *m);  /* chip memory and buffers */

#endif
