/* num.h: numbers in text, whatever the locale.
 *
 * Every file flexmill reads or writes (YAML, G-code, URDF, generated C,
 * JSON, CSV) has '.' as its decimal point, also inside a program that set
 * LC_NUMERIC to a locale with a decimal comma.  Parsing goes through
 * fm_strtod, printing through fm_fmt_double or inside a C-locale scope
 * (fm_locale_c ... fm_locale_restore), which switches the calling thread
 * only (uselocale), so other threads keep their locale.
 */
#ifndef FM_NUM_H
#define FM_NUM_H

#include <locale.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* strtod and strtold in the C locale */
double fm_strtod(const char *s, char **end);
long double fm_strtold(const char *s, char **end);

/* the shortest of %.15g, %.16g and %.17g that reads back as exactly v, in
 * the C locale; buf holds FM_FMT_DOUBLE_SIZE chars; returns buf */
#define FM_FMT_DOUBLE_SIZE 32
char *fm_fmt_double(char buf[FM_FMT_DOUBLE_SIZE], double v);

/* the calling thread prints and parses numbers in the C locale until
 * fm_locale_restore(the returned value) */
locale_t fm_locale_c(void);
void fm_locale_restore(locale_t prev);

#ifdef __cplusplus
}
#endif

#endif
