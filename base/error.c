/* error.c: error reports shared by every stage, and the kernel names */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "base/base.h"

const char *const fm_quantity_name[FM_NQUANT] = {
    "mass", "h", "F_gravity", "F_spring", "tcp_pose", "J_tcp", "Jdqd_tcp",
    "com",
};

void fm_error_set(fm_error *e, int code, const char *fmt, ...)
{
    if (!e || e->code != FM_OK)
        return; // the first error wins: it is the cause, the rest follow
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->code = code;
}

void fm_error_at(fm_error *e, const char *file, int line, int col,
                 const char *fmt, ...)
{
    if (!e || e->code != FM_OK)
        return;
    int n = snprintf(e->msg, sizeof e->msg, "%s:%d:%d: ", file, line, col);
    if (n < 0 || (size_t)n >= sizeof e->msg)
        n = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg + n, sizeof e->msg - n, fmt, ap);
    va_end(ap);
    e->code = FM_BADINPUT;
}

void fm_error_reset(fm_error *e)
{
    if (e) {
        e->code = FM_OK;
        e->msg[0] = '\0';
    }
}
