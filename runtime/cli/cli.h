/* cli.h: the subcommands of `flexmill`, one file each (cmd_*.c).
 *
 * Each returns the process exit code: 0 success, 1 failure, 2 bad usage or
 * bad input.  Each handles --help itself.  Errors go to stderr as
 * "file:line:col: what is wrong" when they have a place in a file;
 * progress of long runs goes to stderr; results go to files or stdout.
 */
#ifndef FM_CLI_H
#define FM_CLI_H

#include "base/out.h"
#include "flexmill.h"

int cmd_gen(int argc, char **argv);
int cmd_inspect(int argc, char **argv);
int cmd_eval(int argc, char **argv);
int cmd_bench(int argc, char **argv);
int cmd_import_urdf(int argc, char **argv);
int cmd_mill(int argc, char **argv);
int cmd_simulate(int argc, char **argv);
int cmd_compensate(int argc, char **argv);

/*---- helpers shared by the subcommands (cli_util.c) ----*/

/* print "flexmill CMD: msg" to stderr and return FM_BADINPUT */
int cli_usage_error(const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));
/* print err->msg to stderr and return err->code (FM_FAIL if unset) */
int cli_report(const fm_error *err);
/* 1 if argv holds -h or --help */
int cli_wants_help(int argc, char **argv);
/* "1.5,-2,3e-3" -> values; strict; returns count or -1 (more than max,
 * or a malformed number) */
int cli_parse_list(const char *s, double *out, int max);
/* a file the user named: path itself if it exists or holds a '/', else
 * the shipped file of that name (or that name + ".yaml") of the installed
 * flexmill, PREFIX/share/flexmill/KIND/ beside PREFIX/bin/flexmill, when
 * there is one (into buf); else path, so that errors name what was typed.
 * kind: "models" or "jobs". */
const char *cli_shipped(const char *path, const char *kind, char *buf,
                        size_t size);

/* the motor torques a run asked for, against the model's effort limits:
 * under key, per actuated joint (of m->nact) the peak |u|, its time, the
 * limit (null if none) and whether it is exceeded; null when torque is 0
 * (a prescribed motion has no motor torque) */
void cli_json_motor_torque(fm_json *js, const char *key, const fm_model *m,
                           int torque, const double *peak,
                           const double *t_peak);
/* "CMD: warning: WHAT: joint 'J' needs ..." on stderr for each joint whose
 * peak exceeds its effort limit (the drives are not modelled as
 * saturating, so the run went on) */
void cli_warn_motor_torque(const char *cmd, const char *what,
                           const fm_model *m, const double *peak,
                           const double *t_peak);

/* what the library's progress reports become on stderr (fm_progress_fn):
 * "STAGE: step i/n (p%)" on one line rewritten in place for step counts,
 * "flexmill: STAGE ..." then "flexmill: STAGE: done in T s" for one-off
 * stages; ctx is a cli_progress */
typedef struct cli_progress {
    double t0; /* start of the current one-off stage */
} cli_progress;
void cli_progress_print(void *ctx, const char *stage, double done,
                        double total);

#endif
