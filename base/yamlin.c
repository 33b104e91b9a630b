/* yamlin.c: strict YAML input with source positions (see yamlin.h).
 *
 * libyaml builds the node graph; everything it does not check is checked
 * here, once, so that the readers of models, jobs and materials only state
 * their schema.  Positions from libyaml are 0-based; every message prints
 * them 1-based.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/ident.h"
#include "base/num.h"
#include "base/yamlin.h"

#define FM_YAML_MAX_DEPTH 256           /* [ and { nesting               */
#define FM_YAML_MAX_BYTES (64 << 20)    /* no input file is this large   */

//---- positions and messages ----

int fm_yline(const yaml_node_t *n)
{
    return n ? (int)n->start_mark.line + 1 : 1;
}

int fm_ycol(const yaml_node_t *n)
{
    return n ? (int)n->start_mark.column + 1 : 1;
}

int fm_yerr(fm_ydoc *d, const yaml_node_t *n, fm_error *err,
            const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    locale_t loc = fm_locale_c(); // numbers in messages as in the files
    vsnprintf(msg, sizeof msg, fmt, ap);
    fm_locale_restore(loc);
    va_end(ap);
    fm_error_at(err, d ? d->path : "?", fm_yline(n), fm_ycol(n), "%s", msg);
    return FM_BADINPUT;
}

// what a node is, for "expected X, got Y" messages
static const char *node_kind(const yaml_node_t *n)
{
    if (!n)
        return "nothing";
    switch (n->type) {
    case YAML_MAPPING_NODE:  return "a mapping";
    case YAML_SEQUENCE_NODE: return "a list";
    case YAML_SCALAR_NODE:
        return n->data.scalar.length ? "a scalar" : "an empty value";
    default:                 return "nothing";
    }
}

// scalar text, quoted for a message and shortened if long
static void quote_scalar(const yaml_node_t *n, char *buf, size_t size)
{
    const char *s = (const char *)n->data.scalar.value;
    size_t len = n->data.scalar.length, max = size - 6;
    if (len <= max)
        snprintf(buf, size, "'%.*s'", (int)len, s);
    else
        snprintf(buf, size, "'%.*s...'", (int)max, s);
}

//---- loading ----

// the mapping key node of pair p must be a plain scalar
static int key_is_scalar(const yaml_node_t *k)
{
    return k && k->type == YAML_SCALAR_NODE;
}

static int same_scalar(const yaml_node_t *a, const yaml_node_t *b)
{
    return a->data.scalar.length == b->data.scalar.length &&
           memcmp(a->data.scalar.value, b->data.scalar.value,
                  a->data.scalar.length) == 0;
}

// a mapping key and its pair index, sorted to find duplicates
typedef struct keyref {
    const yaml_node_t *k;
    int i;
} keyref;

static int keyref_cmp(const void *pa, const void *pb)
{
    const keyref *a = pa, *b = pb;
    size_t la = a->k->data.scalar.length, lb = b->k->data.scalar.length;
    int c = memcmp(a->k->data.scalar.value, b->k->data.scalar.value,
                   la < lb ? la : lb);
    if (c == 0)
        c = (la > lb) - (la < lb);
    return c ? c : a->i - b->i;
}

// the first key of mapping n (in file order) that repeats an earlier one,
// with that earlier one; sorting keeps a mapping of many keys cheap
static int find_duplicate(yaml_document_t *doc, yaml_node_t *n, keyref *ref,
                          const yaml_node_t **dup, const yaml_node_t **first)
{
    yaml_node_pair_t *p0 = n->data.mapping.pairs.start;
    int np = (int)(n->data.mapping.pairs.top - p0);
    for (int i = 0; i < np; i++) {
        ref[i].k = yaml_document_get_node(doc, p0[i].key);
        ref[i].i = i;
    }
    qsort(ref, np, sizeof *ref, keyref_cmp);
    int best = np;
    for (int i = 1; i < np; i++) {
        // within a run of equal keys the first two are the earliest pair
        if (same_scalar(ref[i].k, ref[i - 1].k) &&
            (i < 2 || !same_scalar(ref[i - 1].k, ref[i - 2].k)) &&
            ref[i].i < best) {
            best = ref[i].i;
            *dup = ref[i].k;
            *first = ref[i - 1].k;
        }
    }
    return best < np;
}

// every mapping in the document: scalar keys, none twice.  A linear pass
// over libyaml's node table rather than a walk of the graph, so aliases can
// neither loop nor multiply the work.
static int check_keys(fm_ydoc *d, fm_error *err)
{
    yaml_document_t *doc = &d->doc;
    size_t cap = 0;
    keyref *ref = NULL;
    int rc = 0;
    for (yaml_node_t *n = doc->nodes.start; n < doc->nodes.top && !rc; n++) {
        if (n->type != YAML_MAPPING_NODE)
            continue;
        yaml_node_pair_t *p0 = n->data.mapping.pairs.start;
        size_t np = (size_t)(n->data.mapping.pairs.top - p0);
        for (size_t i = 0; i < np && !rc; i++) {
            yaml_node_t *k = yaml_document_get_node(doc, p0[i].key);
            if (!key_is_scalar(k))
                rc = fm_yerr(d, k, err, "a mapping key must be a plain "
                             "name, not %s", node_kind(k));
        }
        if (rc || np < 2)
            continue;
        if (np > cap) {
            keyref *nr = realloc(ref, np * sizeof *nr);
            if (!nr) {
                fm_error_set(err, FM_FAIL, "%s: out of memory", d->path);
                rc = FM_FAIL;
                break;
            }
            ref = nr;
            cap = np;
        }
        const yaml_node_t *dup = NULL, *first = NULL;
        if (find_duplicate(doc, n, ref, &dup, &first)) {
            char q[96];
            quote_scalar(dup, q, sizeof q);
            rc = fm_yerr(d, dup, err, "duplicate key %s (first at line %d, "
                         "column %d)", q, fm_yline(first), fm_ycol(first));
        }
    }
    free(ref);
    return rc;
}

// libyaml's scanner is quadratic in the depth of flow collections ([ {):
// refuse absurd nesting before it starts.  Brackets inside strings count
// too, which only errs on the safe side far beyond any real file.
static int check_size_and_depth(fm_ydoc *d, FILE *f, fm_error *err)
{
    long size = 0;
    int depth = 0, line = 1, col = 0, c;
    while ((c = getc(f)) != EOF) {
        size++;
        col++;
        if (c == '\n') {
            line++;
            col = 0;
        } else if (c == '[' || c == '{') {
            if (++depth > FM_YAML_MAX_DEPTH) {
                fm_error_at(err, d->path, line, col, "nesting deeper than "
                            "%d levels", FM_YAML_MAX_DEPTH);
                return FM_BADINPUT;
            }
        } else if ((c == ']' || c == '}') && depth > 0) {
            depth--;
        }
        if (size > FM_YAML_MAX_BYTES) {
            fm_error_set(err, FM_BADINPUT, "%s: larger than %d MB", d->path,
                         FM_YAML_MAX_BYTES >> 20);
            return FM_BADINPUT;
        }
    }
    rewind(f);
    return 0;
}

// libyaml's syntax error as "file:line:col: problem (context)"
static int syntax_error(fm_ydoc *d, yaml_parser_t *p, fm_error *err)
{
    const char *what = p->problem ? p->problem : "malformed YAML";
    if (p->error == YAML_MEMORY_ERROR) {
        fm_error_set(err, FM_FAIL, "%s: out of memory while parsing",
                     d->path);
        return FM_FAIL;
    }
    if (p->error == YAML_READER_ERROR) {
        // the reader reports a byte offset, not a line
        fm_error_at(err, d->path, 1, 1, "%s (at byte %zu)", what,
                    p->problem_offset);
        return FM_BADINPUT;
    }
    if (p->context)
        fm_error_at(err, d->path, (int)p->problem_mark.line + 1,
                    (int)p->problem_mark.column + 1, "%s %s (line %d)",
                    what, p->context, (int)p->context_mark.line + 1);
    else
        fm_error_at(err, d->path, (int)p->problem_mark.line + 1,
                    (int)p->problem_mark.column + 1, "%s", what);
    return FM_BADINPUT;
}

int fm_ydoc_load(fm_ydoc *d, const char *path, fm_error *err)
{
    memset(d, 0, sizeof *d);
    if (strlen(path) >= sizeof d->path) {
        fm_error_set(err, FM_BADINPUT, "%.100s...: path too long", path);
        return FM_BADINPUT;
    }
    strcpy(d->path, path);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fm_error_set(err, FM_BADINPUT, "%s: cannot open: %s", path,
                     FM_STRERROR(errno));
        return FM_BADINPUT;
    }
    if (check_size_and_depth(d, f, err)) {
        fclose(f);
        return fm_error_code(err);
    }
    yaml_parser_t p;
    if (!yaml_parser_initialize(&p)) {
        fclose(f);
        fm_error_set(err, FM_FAIL, "%s: cannot initialise libyaml", path);
        return FM_FAIL;
    }
    yaml_parser_set_input_file(&p, f);
    int rc = 0;
    if (!yaml_parser_load(&p, &d->doc)) {
        rc = syntax_error(d, &p, err);
    } else {
        d->loaded = 1;
        if (!yaml_document_get_root_node(&d->doc)) {
            rc = FM_BADINPUT;
            fm_error_at(err, path, 1, 1, "empty document");
        } else {
            // a second document would be silently ignored: refuse it
            yaml_document_t next;
            if (!yaml_parser_load(&p, &next)) {
                rc = syntax_error(d, &p, err);
            } else {
                yaml_node_t *r = yaml_document_get_root_node(&next);
                if (r)
                    rc = fm_yerr(d, r, err, "a second YAML document; a "
                                 "file holds exactly one");
                yaml_document_delete(&next);
            }
        }
        if (rc == 0)
            rc = check_keys(d, err);
    }
    yaml_parser_delete(&p);
    fclose(f);
    if (rc)
        fm_ydoc_free(d);
    return rc;
}

void fm_ydoc_free(fm_ydoc *d)
{
    if (d && d->loaded) {
        yaml_document_delete(&d->doc);
        d->loaded = 0;
    }
}

yaml_node_t *fm_ydoc_root(fm_ydoc *d)
{
    return d->loaded ? yaml_document_get_root_node(&d->doc) : NULL;
}

//---- structure ----

int fm_yis_map(const yaml_node_t *n)
{
    return n && n->type == YAML_MAPPING_NODE;
}

int fm_yis_seq(const yaml_node_t *n)
{
    return n && n->type == YAML_SEQUENCE_NODE;
}

int fm_yis_scalar(const yaml_node_t *n)
{
    return n && n->type == YAML_SCALAR_NODE;
}

int fm_yseq_len(const yaml_node_t *n)
{
    if (!fm_yis_seq(n))
        return 0;
    return (int)(n->data.sequence.items.top - n->data.sequence.items.start);
}

yaml_node_t *fm_yseq_at(fm_ydoc *d, yaml_node_t *seq, int i)
{
    if (i < 0 || i >= fm_yseq_len(seq))
        return NULL;
    return yaml_document_get_node(&d->doc, seq->data.sequence.items.start[i]);
}

int fm_ymap_len(const yaml_node_t *n)
{
    if (!fm_yis_map(n))
        return 0;
    return (int)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
}

yaml_node_t *fm_ymap_key_at(fm_ydoc *d, yaml_node_t *map, int i)
{
    if (i < 0 || i >= fm_ymap_len(map))
        return NULL;
    return yaml_document_get_node(&d->doc,
                                  map->data.mapping.pairs.start[i].key);
}

yaml_node_t *fm_ymap_val_at(fm_ydoc *d, yaml_node_t *map, int i)
{
    if (i < 0 || i >= fm_ymap_len(map))
        return NULL;
    return yaml_document_get_node(&d->doc,
                                  map->data.mapping.pairs.start[i].value);
}

// the scalar node n equals the C string s
static int scalar_is(const yaml_node_t *n, const char *s)
{
    size_t len = strlen(s);
    return fm_yis_scalar(n) && n->data.scalar.length == len &&
           memcmp(n->data.scalar.value, s, len) == 0;
}

yaml_node_t *fm_ymap_get(fm_ydoc *d, yaml_node_t *map, const char *key)
{
    int n = fm_ymap_len(map);
    for (int i = 0; i < n; i++)
        if (scalar_is(fm_ymap_key_at(d, map, i), key))
            return fm_ymap_val_at(d, map, i);
    return NULL;
}

yaml_node_t *fm_ymap_need(fm_ydoc *d, yaml_node_t *map, const char *key,
                          fm_error *err)
{
    if (!fm_yis_map(map)) {
        fm_yerr(d, map, err, "expected a mapping with '%s', got %s", key,
                node_kind(map));
        return NULL;
    }
    yaml_node_t *v = fm_ymap_get(d, map, key);
    if (!v)
        fm_yerr(d, map, err, "missing '%s'", key);
    return v;
}

int fm_ymap_check(fm_ydoc *d, yaml_node_t *map, const char *const *allowed,
                  fm_error *err)
{
    if (!fm_yis_map(map))
        return fm_yerr(d, map, err, "expected a mapping, got %s",
                       node_kind(map));
    int n = fm_ymap_len(map);
    for (int i = 0; i < n; i++) {
        yaml_node_t *k = fm_ymap_key_at(d, map, i);
        int ok = 0;
        for (const char *const *a = allowed; *a && !ok; a++)
            ok = scalar_is(k, *a);
        if (ok)
            continue;
        char q[96], list[400];
        size_t len = 0;
        list[0] = 0;
        for (const char *const *a = allowed; *a && len < sizeof list; a++)
            len += snprintf(list + len, sizeof list - len, "%s%s",
                            a == allowed ? "" : ", ", *a);
        quote_scalar(k, q, sizeof q);
        return fm_yerr(d, k, err, "unknown key %s (expected one of: %s)", q,
                       list);
    }
    return 0;
}

//---- numbers ----

/* The number grammar, parsed by recursive descent over the scalar text:
 *   expr    = term { ('+' | '-') term }
 *   term    = unary { ('*' | '/') unary }
 *   unary   = ('+' | '-') unary | primary
 *   primary = literal | 'pi' | '(' expr ')'
 *   literal = digits [ '.' [digits] ] [ exp ] | '.' digits [ exp ]
 *   exp     = ('e' | 'E') [ '+' | '-' ] digits
 * Hex, nan and inf are not in the language, so strtod only ever sees a
 * literal that the grammar already accepted. */
typedef struct numparse {
    const char *s;     /* whole text */
    size_t len;
    size_t pos;
    int depth;         /* parentheses and unary signs: bounded recursion */
    const char *why;   /* first problem, static text */
} numparse;

#define NUM_MAX_DEPTH 64

static void np_skip(numparse *np)
{
    while (np->pos < np->len &&
           (np->s[np->pos] == ' ' || np->s[np->pos] == '\t'))
        np->pos++;
}

static int np_peek(numparse *np)
{
    np_skip(np);
    return np->pos < np->len ? (unsigned char)np->s[np->pos] : 0;
}

static int is_digit(int c)
{
    return c >= '0' && c <= '9';
}

static int is_word(int c)
{
    return c == '_' || is_digit(c) || (c >= 'a' && c <= 'z') ||
           (c >= 'A' && c <= 'Z');
}

static int np_fail(numparse *np, const char *why)
{
    if (!np->why)
        np->why = why;
    return FM_BADINPUT;
}

static size_t np_digits(numparse *np, size_t i)
{
    while (i < np->len && is_digit((unsigned char)np->s[i]))
        i++;
    return i;
}

static int np_literal(numparse *np, double *v)
{
    size_t i = np->pos, start = i;
    size_t e = np_digits(np, i);
    int ndig = (int)(e - i);
    i = e;
    if (i < np->len && np->s[i] == '.') {
        e = np_digits(np, i + 1);
        ndig += (int)(e - i - 1);
        i = e;
    }
    if (ndig == 0)
        return np_fail(np, "not a number");
    if (i < np->len && (np->s[i] == 'e' || np->s[i] == 'E')) {
        size_t j = i + 1;
        if (j < np->len && (np->s[j] == '+' || np->s[j] == '-'))
            j++;
        e = np_digits(np, j);
        if (e == j)
            return np_fail(np, "exponent without digits");
        i = e;
    }
    char buf[128];
    if (i - start >= sizeof buf)
        return np_fail(np, "literal too long");
    memcpy(buf, np->s + start, i - start);
    buf[i - start] = 0;
    errno = 0;
    double x = fm_strtod(buf, NULL);
    if (isinf(x))
        return np_fail(np, "number out of range");
    np->pos = i;
    *v = x;
    return 0;
}

static int np_expr(numparse *np, double *v);

static int np_primary(numparse *np, double *v)
{
    int c = np_peek(np);
    if (c == '(') {
        if (++np->depth > NUM_MAX_DEPTH)
            return np_fail(np, "expression nested too deeply");
        np->pos++;
        if (np_expr(np, v))
            return FM_BADINPUT;
        if (np_peek(np) != ')')
            return np_fail(np, "missing ')'");
        np->pos++;
        np->depth--;
        return 0;
    }
    if (c == 'p' && np->pos + 1 < np->len && np->s[np->pos + 1] == 'i') {
        size_t after = np->pos + 2;
        int c2 = after < np->len ? (unsigned char)np->s[after] : 0;
        if (!is_word(c2)) {
            np->pos = after;
            *v = M_PI;
            return 0;
        }
    }
    if (is_digit(c) || c == '.')
        return np_literal(np, v);
    return np_fail(np, c ? "not a number" : "missing operand");
}

static int np_unary(numparse *np, double *v)
{
    int c = np_peek(np);
    if (c == '+' || c == '-') {
        if (++np->depth > NUM_MAX_DEPTH)
            return np_fail(np, "expression nested too deeply");
        np->pos++;
        if (np_unary(np, v))
            return FM_BADINPUT;
        np->depth--;
        if (c == '-')
            *v = -*v;
        return 0;
    }
    return np_primary(np, v);
}

static int np_term(numparse *np, double *v)
{
    if (np_unary(np, v))
        return FM_BADINPUT;
    for (;;) {
        int c = np_peek(np);
        if (c != '*' && c != '/')
            return 0;
        np->pos++;
        double r;
        if (np_unary(np, &r))
            return FM_BADINPUT;
        if (c == '/' && r == 0)
            return np_fail(np, "division by zero");
        *v = c == '*' ? *v * r : *v / r;
    }
}

static int np_expr(numparse *np, double *v)
{
    if (np_term(np, v))
        return FM_BADINPUT;
    for (;;) {
        int c = np_peek(np);
        if (c != '+' && c != '-')
            return 0;
        np->pos++;
        double r;
        if (np_term(np, &r))
            return FM_BADINPUT;
        *v = c == '+' ? *v + r : *v - r;
    }
}

// parse the whole of s; NULL on success, else the reason
static const char *parse_number(const char *s, size_t len, double *out)
{
    numparse np = {s, len, 0, 0, NULL};
    double v = 0;
    if (np_peek(&np) == 0)
        return "empty";
    if (np_expr(&np, &v))
        return np.why;
    if (np_peek(&np) != 0)
        return "unexpected text after the number";
    if (!isfinite(v))
        return "result out of range";
    *out = v;
    return NULL;
}

// a scalar that may hold a number or a boolean: plain style only, so that
// "3" in quotes stays a string as YAML means it
static int need_plain_scalar(fm_ydoc *d, yaml_node_t *n, const char *what,
                             fm_error *err)
{
    if (!fm_yis_scalar(n) || n->data.scalar.length == 0)
        return fm_yerr(d, n, err, "expected %s, got %s", what, node_kind(n));
    if (n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) {
        char q[96];
        quote_scalar(n, q, sizeof q);
        return fm_yerr(d, n, err, "expected %s, got the quoted string %s",
                       what, q);
    }
    return 0;
}

int fm_ynum(fm_ydoc *d, yaml_node_t *n, double *out, fm_error *err)
{
    if (need_plain_scalar(d, n, "a number", err))
        return FM_BADINPUT;
    const char *why = parse_number((const char *)n->data.scalar.value,
                                   n->data.scalar.length, out);
    if (why) {
        char q[96];
        quote_scalar(n, q, sizeof q);
        return fm_yerr(d, n, err, "bad number %s: %s", q, why);
    }
    return 0;
}

int fm_ynum_range(fm_ydoc *d, yaml_node_t *n, double lo, double hi,
                  double *out, fm_error *err)
{
    double v;
    if (fm_ynum(d, n, &v, err))
        return FM_BADINPUT;
    if (!(v >= lo && v <= hi))
        return fm_yerr(d, n, err, "%.17g is out of range [%g, %g]", v, lo,
                       hi);
    *out = v;
    return 0;
}

int fm_yint(fm_ydoc *d, yaml_node_t *n, long lo, long hi, long *out,
            fm_error *err)
{
    if (need_plain_scalar(d, n, "an integer", err))
        return FM_BADINPUT;
    const char *s = (const char *)n->data.scalar.value;
    size_t len = n->data.scalar.length, i = 0;
    if (s[0] == '+' || s[0] == '-')
        i++;
    int ok = i < len;
    for (size_t j = i; j < len; j++)
        ok = ok && is_digit((unsigned char)s[j]);
    char q[96];
    quote_scalar(n, q, sizeof q);
    if (!ok)
        return fm_yerr(d, n, err, "expected an integer, got %s", q);
    errno = 0;
    long v = strtol(s, NULL, 10);
    if (errno == ERANGE || v < lo || v > hi)
        return fm_yerr(d, n, err, "integer %s is out of range [%ld, %ld]", q,
                       lo, hi);
    *out = v;
    return 0;
}

int fm_yvec(fm_ydoc *d, yaml_node_t *n, double *out, int len, fm_error *err)
{
    if (!fm_yis_seq(n))
        return fm_yerr(d, n, err, "expected a list of %d numbers, got %s",
                       len, node_kind(n));
    if (fm_yseq_len(n) != len)
        return fm_yerr(d, n, err, "expected a list of %d numbers, got %d",
                       len, fm_yseq_len(n));
    for (int i = 0; i < len; i++)
        if (fm_ynum(d, fm_yseq_at(d, n, i), &out[i], err))
            return FM_BADINPUT;
    return 0;
}

//---- strings ----

int fm_ybool(fm_ydoc *d, yaml_node_t *n, int *out, fm_error *err)
{
    static const char *const yes[] = {"true", "True", "TRUE", NULL};
    static const char *const no[] = {"false", "False", "FALSE", NULL};
    if (need_plain_scalar(d, n, "true or false", err))
        return FM_BADINPUT;
    for (int i = 0; yes[i]; i++) {
        if (scalar_is(n, yes[i])) {
            *out = 1;
            return 0;
        }
        if (scalar_is(n, no[i])) {
            *out = 0;
            return 0;
        }
    }
    char q[96];
    quote_scalar(n, q, sizeof q);
    return fm_yerr(d, n, err, "expected true or false, got %s", q);
}

int fm_ystr(fm_ydoc *d, yaml_node_t *n, char *buf, size_t size, fm_error *err)
{
    if (!fm_yis_scalar(n))
        return fm_yerr(d, n, err, "expected a string, got %s", node_kind(n));
    size_t len = n->data.scalar.length;
    if (memchr(n->data.scalar.value, 0, len))
        return fm_yerr(d, n, err, "string contains a NUL character");
    if (len + 1 > size) {
        char q[96];
        quote_scalar(n, q, sizeof q);
        return fm_yerr(d, n, err, "string %s is too long (at most %zu "
                       "characters)", q, size - 1);
    }
    memcpy(buf, n->data.scalar.value, len);
    buf[len] = 0;
    return 0;
}

int fm_yident(fm_ydoc *d, yaml_node_t *n, char *buf, size_t size,
              fm_error *err)
{
    if (fm_ystr(d, n, buf, size, err))
        return FM_BADINPUT;
    if (!fm_ident_ok(buf)) {
        char q[96];
        quote_scalar(n, q, sizeof q);
        buf[0] = 0;
        return fm_yerr(d, n, err, "invalid name %s: use letters, digits and "
                       "'_', not starting with a digit or 'fm_', and not a "
                       "C keyword or a reserved name", q);
    }
    return 0;
}

int fm_yenum(fm_ydoc *d, yaml_node_t *n, const char *const *choices,
             int *out, fm_error *err)
{
    if (!fm_yis_scalar(n))
        return fm_yerr(d, n, err, "expected a name, got %s", node_kind(n));
    for (int i = 0; choices[i]; i++) {
        if (scalar_is(n, choices[i])) {
            *out = i;
            return 0;
        }
    }
    char q[96], list[400];
    size_t len = 0;
    list[0] = 0;
    for (int i = 0; choices[i] && len < sizeof list; i++)
        len += snprintf(list + len, sizeof list - len, "%s%s", i ? ", " : "",
                        choices[i]);
    quote_scalar(n, q, sizeof q);
    return fm_yerr(d, n, err, "unknown value %s (expected one of: %s)", q,
                   list);
}

//---- paths ----

int fm_ypath_rel(const fm_ydoc *d, const char *rel, char *buf, size_t size)
{
    const char *slash = strrchr(d->path, '/');
    int n;
    if (rel[0] == '/' || !slash)
        n = snprintf(buf, size, "%s", rel);
    else
        n = snprintf(buf, size, "%.*s/%s", (int)(slash - d->path), d->path,
                     rel);
    return n < 0 || (size_t)n >= size ? FM_BADINPUT : FM_OK;
}
