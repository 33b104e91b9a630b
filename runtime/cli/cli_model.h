/* cli_model.h: what the model-facing subcommands (eval, inspect, bench)
 * share: option matching, reading a model (YAML or URDF), and setting the
 * state from --q/--qd/--pose/--param.
 */
#ifndef FM_CLI_MODEL_H
#define FM_CLI_MODEL_H

#include "flexmill.h"
#include "load/load.h"
#include "generator/topo.h"

/* "--name VALUE" or "--name=VALUE" at argv[*i]: 1 and *val set (and *i
 * advanced past VALUE), 0 if argv[*i] is another option, -1 if VALUE is
 * missing */
int cli_opt(int argc, char **argv, int *i, const char *name, const char **val);

/* --backend tcc|cc into *b; FM_BADINPUT (message printed) otherwise */
int cli_backend(const char *cmd, const char *s, enum fm_backend *b);

/* a model file: .urdf is imported in memory (via a temporary YAML), any
 * other name is read as YAML */
int cli_read_topo(const char *path, fm_topo *t, fm_error *err);

/* apply one "NAME=V" parameter override to p (the model's parameter
 * vector); FM_BADINPUT and a message naming the model's parameters */
int cli_param_set(const fm_model *m, double *p, const char *s, fm_error *err);

/* the state options of eval and inspect, as given */
typedef struct cli_state {
    const char *q, *qd, *pose; /* NULL: not given                       */
    const char *param[64];     /* "NAME=V" as given                      */
    int nparam;
    int rigid;
} cli_state;

/* parse one state option at argv[*i]: 1 consumed, 0 not a state option,
 * FM_BADINPUT-style negative (-1) on a missing value (message printed) */
int cli_state_opt(const char *cmd, int argc, char **argv, int *i,
                  cli_state *s);

/* fill d->p and the chosen variant's state (d->q, d->qd flexible; d->qr,
 * d->qdr rigid), in the variant's DOF order; with no --q and no --pose the
 * model's first named pose is used, else zero.  *pose_used receives the
 * pose's name or NULL.  Returns 0, or FM_BADINPUT with a message printed. */
int cli_state_apply(const char *cmd, const cli_state *s, const fm_model *m,
                    fm_data *d, const char **pose_used);

#endif
