/* cli_util.c: argument helpers shared by the subcommands */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "cli/cli.h"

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
        double v = strtod(s, &end);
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
