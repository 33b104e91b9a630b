/* comp_out.h: the outputs of `flexmill compensate` (nodes, G-code, CSV,
 * summary, plots, report), each written atomically */
#ifndef FM_COMP_OUT_H
#define FM_COMP_OUT_H

#include "comp/comp.h"

typedef struct fm_comp_outputs {
    const fm_simjob *sj;
    const fm_model *m;
    const double *param;
    const fm_comp_cfg *cfg;
    const fm_comp_result *res;
    const fm_traj *nodes;          /* the compensated nodes             */
    const char *eval_model;        /* --evaluate-on, or NULL            */
    const fm_comp_eval *eval_before, *eval_after; /* on that model      */
    int plots;
    double chord_tol;              /* path.nc: m; 0: 1 um               */
    const fm_model *eval_m;        /* the --evaluate-on model, or NULL  */
    const double *eval_param;      /* and its parameters                */
} fm_comp_outputs;

/* before a long run: dir can take files, and gnuplot runs when plots are
 * asked for (else the minutes of simulations would be lost at the end) */
int fm_comp_outputs_check(const char *dir, int plots, fm_error *err);

/* write every output into dir: each under a temporary name first, all
 * renamed into place together at the end (report.html last), so that a
 * failed or killed run leaves the previous results as they were.  Runs
 * three more simulations (the initial, repositioned and final nodes) for
 * trajectories.csv and the plots. */
int fm_comp_write_outputs(const fm_comp_outputs *o, const char *dir,
                          fm_error *err);

#endif
