/* num.c: numbers in text in the C locale, whatever the program's (num.h) */
#define _GNU_SOURCE /* strtod_l */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

#include "base/num.h"

// the C locale object, made once and never freed: it never changes, so
// every thread may use it
static locale_t c_locale;
static pthread_once_t c_once = PTHREAD_ONCE_INIT;

static void make_c_locale(void)
{
    c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
}

// the C locale, or 0 if it could not be made (then the program's applies)
static locale_t c_loc(void)
{
    pthread_once(&c_once, make_c_locale);
    return c_locale;
}

double fm_strtod(const char *s, char **end)
{
    locale_t c = c_loc();
    return c ? strtod_l(s, end, c) : strtod(s, end);
}

long double fm_strtold(const char *s, char **end)
{
    locale_t c = c_loc();
    return c ? strtold_l(s, end, c) : strtold(s, end);
}

locale_t fm_locale_c(void)
{
    locale_t c = c_loc();
    return c ? uselocale(c) : (locale_t)0;
}

void fm_locale_restore(locale_t prev)
{
    if (prev)
        uselocale(prev);
}

char *fm_fmt_double(char buf[FM_FMT_DOUBLE_SIZE], double v)
{
    if (!buf)
        return NULL;
    locale_t prev = fm_locale_c();
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, FM_FMT_DOUBLE_SIZE, "%.*g", prec, v);
        if (fm_strtod(buf, NULL) == v)
            break;
    }
    fm_locale_restore(prev);
    return buf;
}
