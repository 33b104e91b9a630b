/* cli_util.c: argument helpers shared by the subcommands */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/clock.h"
#include "base/num.h"
#include "cli/cli.h"

// PREFIX/share/flexmill from PREFIX/bin/flexmill (FM_REL_DATADIR, relative
// to the executable's directory, comes from cmake/package.cmake)
const char *cli_shipped(const char *path, const char *kind, char *buf,
                        size_t size)
{
#ifdef FM_REL_DATADIR
    if (strchr(path, '/') || access(path, F_OK) == 0)
        return path;
    char exe[1024];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0)
        return path;
    exe[n] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash)
        return path;
    *slash = 0;
    static const char *const ext[2] = {"", ".yaml"};
    for (int i = 0; i < 2; i++) {
        int len = snprintf(buf, size, "%s/%s/%s/%s%s", exe, FM_REL_DATADIR,
                           kind, path, ext[i]);
        if (len > 0 && (size_t)len < size && access(buf, R_OK) == 0)
            return buf;
    }
#else
    (void)kind, (void)buf, (void)size;
#endif
    return path;
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "flexmill %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'flexmill %s --help')\n", cmd);
    return FM_BADINPUT;
}

int cli_report(const fm_error *err)
{
    fprintf(stderr, "%s\n", err->msg[0] ? err->msg : "flexmill: failed");
    return err->code ? err->code : FM_FAIL;
}

int cli_wants_help(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help"))
            return 1;
    return 0;
}

int cli_parse_list(const char *s, double *out, int max)
{
    int n = 0;
    if (!*s)
        return 0;
    for (;;) {
        char *end;
        errno = 0;
        double v = fm_strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(v) || n >= max)
            return -1;
        out[n++] = v;
        if (*end == 0)
            return n;
        if (*end != ',')
            return -1;
        s = end + 1;
    }
}

void cli_progress_print(void *ctx, const char *stage, double done,
                        double total)
{
    cli_progress *p = ctx;
    if (total > 1) {
        fprintf(stderr, "\r%s: step %.0f/%.0f (%.0f%%)", stage, done, total,
                100.0 * done / total);
        if (done >= total)
            fputc('\n', stderr);
    } else if (total == 0) {
        fprintf(stderr, "flexmill: %s\n", stage);
    } else if (done < total) {
        p->t0 = fm_now();
        fprintf(stderr, "flexmill: %s ...\n", stage);
    } else {
        fprintf(stderr, "flexmill: %s: done in %.2f s\n", stage,
                fm_now() - p->t0);
    }
}

void cli_json_motor_torque(fm_json *js, const char *key, const fm_model *m,
                           int torque, const double *peak,
                           const double *t_peak)
{
    if (!torque) {
        fm_json_num(js, key, NAN);
        return;
    }
    fm_json_arr(js, key);
    for (int i = 0; i < m->nact; i++) {
        int d = m->act_dof[i];
        double lim = m->tau_max ? m->tau_max[d] : INFINITY;
        fm_json_obj(js, NULL);
        fm_json_str(js, "joint", m->dof_name[d]);
        fm_json_num(js, "peak", peak[i]);
        fm_json_num(js, "t_peak", t_peak[i]);
        fm_json_num(js, "limit", lim);
        fm_json_bool(js, "exceeded", peak[i] > lim);
        fm_json_end_obj(js);
    }
    fm_json_end_arr(js);
}

void cli_warn_motor_torque(const char *cmd, const char *what,
                           const fm_model *m, const double *peak,
                           const double *t_peak)
{
    for (int i = 0; m->tau_max && i < m->nact; i++) {
        int d = m->act_dof[i];
        if (peak[i] > m->tau_max[d])
            fprintf(stderr, "%s: warning: %s%sjoint '%s' needs %.4g at t = "
                    "%.6f s, above its effort limit %.4g: its drive would "
                    "saturate, which the simulation does not model\n", cmd,
                    what ? what : "", what ? ": " : "", m->dof_name[d],
                    peak[i], t_peak[i], m->tau_max[d]);
    }
}
