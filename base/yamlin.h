/* yamlin.h: strict YAML input with source positions, shared by every
 * reader (robot models, jobs, materials).
 *
 * libyaml parses; this adds what it lacks: duplicate-key detection, strict
 * number parsing, unknown-key checks, and diagnostics as
 * "file:line:col: what is wrong" with 1-based positions.
 */
#ifndef FM_YAMLIN_H
#define FM_YAMLIN_H

#include <yaml.h>
#include "base/base.h"

typedef struct fm_ydoc {
    yaml_document_t doc;
    char path[512];
    int loaded;
} fm_ydoc;

/* parse a whole file; rejects syntax errors, an empty document and
 * duplicate keys in any mapping */
int fm_ydoc_load(fm_ydoc *d, const char *path, fm_error *err);
void fm_ydoc_free(fm_ydoc *d);
yaml_node_t *fm_ydoc_root(fm_ydoc *d);

/* report at a node: "path:line:col: msg" with code FM_BADINPUT; returns
 * FM_BADINPUT so that callers can write `return fm_yerr(...)`.  Every
 * function here returns FM_OK, or FM_BADINPUT (FM_FAIL when out of memory
 * or a file cannot be read) with err filled. */
int fm_yerr(fm_ydoc *d, const yaml_node_t *n, fm_error *err,
            const char *fmt, ...) __attribute__((format(printf, 4, 5)));

/* mapping access: the value node of key, or NULL */
yaml_node_t *fm_ymap_get(fm_ydoc *d, yaml_node_t *map, const char *key);
/* as fm_ymap_get, but a missing key is an error naming the key */
yaml_node_t *fm_ymap_need(fm_ydoc *d, yaml_node_t *map, const char *key,
                          fm_error *err);
/* every key of map must be in allowed (NULL-terminated) */
int fm_ymap_check(fm_ydoc *d, yaml_node_t *map, const char *const *allowed,
                  fm_error *err);
int fm_yis_map(const yaml_node_t *n);
int fm_yis_seq(const yaml_node_t *n);
int fm_yis_scalar(const yaml_node_t *n);
int fm_yseq_len(const yaml_node_t *n);
yaml_node_t *fm_yseq_at(fm_ydoc *d, yaml_node_t *seq, int i);
/* the key node and value node of pair i of a mapping (for iteration) */
int fm_ymap_len(const yaml_node_t *n);
yaml_node_t *fm_ymap_key_at(fm_ydoc *d, yaml_node_t *map, int i);
yaml_node_t *fm_ymap_val_at(fm_ydoc *d, yaml_node_t *map, int i);

/* scalars.  Numbers are parsed strictly: a decimal literal, or a small
 * arithmetic expression of literals and `pi` with + - * / and parentheses
 * (so "-pi/2" works); nan, inf and trailing garbage are errors. */
int fm_ynum(fm_ydoc *d, yaml_node_t *n, double *out, fm_error *err);
int fm_ynum_range(fm_ydoc *d, yaml_node_t *n, double lo, double hi,
                  double *out, fm_error *err); /* lo <= v <= hi */
int fm_yint(fm_ydoc *d, yaml_node_t *n, long lo, long hi, long *out,
            fm_error *err);
int fm_yvec(fm_ydoc *d, yaml_node_t *n, double *out, int len, fm_error *err);
int fm_ybool(fm_ydoc *d, yaml_node_t *n, int *out, fm_error *err);
/* string scalar copied into buf (error if longer than size-1) */
int fm_ystr(fm_ydoc *d, yaml_node_t *n, char *buf, size_t size, fm_error *err);
/* string that must pass fm_ident_ok (names that reach generated C) */
int fm_yident(fm_ydoc *d, yaml_node_t *n, char *buf, size_t size,
              fm_error *err);
/* string that must be one of choices (NULL-terminated); index out */
int fm_yenum(fm_ydoc *d, yaml_node_t *n, const char *const *choices,
             int *out, fm_error *err);

/* position of a node, 1-based */
int fm_yline(const yaml_node_t *n);
int fm_ycol(const yaml_node_t *n);

/* a path relative to the directory of the document (for includes such as
 * a job's material file); result in buf; FM_BADINPUT if it does not fit */
int fm_ypath_rel(const fm_ydoc *d, const char *rel, char *buf, size_t size);

#endif
