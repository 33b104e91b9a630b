/* error.c: error reports shared by every stage, and the kernel names */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "base/base.h"
#include "base/num.h"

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
    locale_t loc = fm_locale_c(); // numbers in messages as in the files
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    fm_locale_restore(loc);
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
    locale_t loc = fm_locale_c();
    vsnprintf(e->msg + n, sizeof e->msg - n, fmt, ap);
    fm_locale_restore(loc);
    va_end(ap);
    e->code = FM_BADINPUT;
}

// strerror_r is the GNU one (returning the text, maybe not in buf) or the
// XSI one (returning 0 or an error number) depending on the feature macros;
// the type of its result picks the reading
static const char *gnu_text(char *r, char *buf)
{
    (void)buf;
    return r;
}

static const char *xsi_text(int r, char *buf)
{
    return r == 0 ? buf : NULL;
}

#define STRERROR_TEXT(r, buf) \
    _Generic((r), char *: gnu_text, default: xsi_text)((r), (buf))

const char *fm_strerror(int errnum, char *buf, size_t size)
{
    if (!buf || size == 0)
        return "unknown error";
    buf[0] = 0;
    const char *s = STRERROR_TEXT(strerror_r(errnum, buf, size), buf);
    if (!s || !s[0]) {
        snprintf(buf, size, "error %d", errnum);
        s = buf;
    }
    return s;
}

int fm_error_code(const fm_error *e)
{
    return e && e->code != FM_OK ? e->code : FM_FAIL;
}

void fm_error_reset(fm_error *e)
{
    if (e) {
        e->code = FM_OK;
        e->msg[0] = '\0';
    }
}
