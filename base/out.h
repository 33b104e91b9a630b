/* out.h: output files that never leave half-written results.
 *
 * Every result is written to a temporary file beside its destination and
 * renamed over it only once complete, so a failed run keeps the previous
 * good result.  Also a small JSON writer for machine-readable results.
 */
#ifndef FM_OUT_H
#define FM_OUT_H

#include <stdio.h>
#include "base/base.h"

typedef struct fm_out {
    FILE *f;
    char path[1024];
    char tmp[1100];
} fm_out;

/* open path for writing via a temporary file; NULL and err on failure */
FILE *fm_out_open(fm_out *o, const char *path, fm_error *err);
/* flush, close and rename into place; on any error remove the temporary */
int fm_out_commit(fm_out *o, fm_error *err);
/* give up: remove the temporary (safe to call after commit or twice) */
void fm_out_abort(fm_out *o);

/* mkdir -p */
int fm_mkdir_p(const char *dir, fm_error *err);
/* dir + "/" + name into buf; FM_BADINPUT if it does not fit */
int fm_path_join(char *buf, size_t size, const char *dir, const char *name);

/*---- JSON ----*/

typedef struct fm_json {
    FILE *f;
    int depth;
    int count[64];      /* members written at each depth */
} fm_json;

void fm_json_init(fm_json *j, FILE *f);
/* key is the member name inside an object, NULL inside an array */
void fm_json_obj(fm_json *j, const char *key);   /* { */
void fm_json_arr(fm_json *j, const char *key);   /* [ */
void fm_json_end_obj(fm_json *j);
void fm_json_end_arr(fm_json *j);
void fm_json_num(fm_json *j, const char *key, double v); /* %.17g; non-finite -> null */
void fm_json_int(fm_json *j, const char *key, long v);
void fm_json_bool(fm_json *j, const char *key, int v);
void fm_json_str(fm_json *j, const char *key, const char *s);
void fm_json_nums(fm_json *j, const char *key, const double *v, int n);
/* rows x cols row-major as an array of arrays */
void fm_json_mat(fm_json *j, const char *key, const double *v, int rows,
                 int cols);
/* finish: newline after the top-level value */
void fm_json_done(fm_json *j);

#endif
