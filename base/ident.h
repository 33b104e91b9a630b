/* ident.h: names from input files that may reach generated C */
#ifndef FM_IDENT_H
#define FM_IDENT_H

#include "base/base.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if s is a valid C identifier shorter than FM_NAME_MAX and not a
 * reserved word of C, of <math.h> or of the generated code */
int fm_ident_ok(const char *s);

/* 1 if s is one of those reserved words (the one list: fm_ident_ok and the
 * emitter's local names both use it) */
int fm_ident_reserved(const char *s);

#ifdef __cplusplus
}
#endif

#endif
