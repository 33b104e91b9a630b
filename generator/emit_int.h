/* emit_int.h: the emitter's plan of one function, shared by emit.c
 * (planning, printing statements) and emit_file.c (files, templates) */
#ifndef FM_EMIT_INT_H
#define FM_EMIT_INT_H

#include <stdio.h>
#include "generator/emit.h"

enum { USE_Q = 1, USE_QD = 2, USE_P = 4, USE_OUT = 8, USE_W = 16,
       USE_QDD = 32 };

typedef struct stmt {
    fm_ex node;        /* the value computed (an output's root: unresolved) */
    int out;           /* output index, or -1 for a temporary              */
    int chunk;
    int dup;           /* its candidate name is taken by an earlier one    */
    char name[48];     /* temporaries: local name (hint, S3/C3 or t12)     */
} stmt;

typedef struct plan {
    const fm_expool *x;
    int top;                  /* nodes 0..top-1 are considered           */
    unsigned char *need;      /* needed by some output                   */
    unsigned char *mat;       /* a statement of its own                  */
    int32_t *uses, *size;     /* resolved references; inline size       */
    int32_t *st;              /* node -> its statement, or -1            */
    int32_t *slot;            /* node -> w slot, or -1 (a local)          */
    int32_t *last;            /* node -> last chunk that references it    */
    int32_t *partner;         /* sin(x) <-> cos(x), or -1                 */
    stmt *s;
    int ns, nstmt_cap;
    int nchunk, nwork;
    int max_stmts;            /* chunk c holds statements from c*max_stmts */
    int out_w;                /* output i goes to w[out_w + i]; -1: out[i] */
    int qdd_w;                /* qdd[i] is read from w[qdd_w + i] (the
                                 inverse dynamics); -1: qdd is refused   */
    const char *in_name;      /* what the qdd leaves are called: "qdd",
                                 or "tau" for the forward dynamics       */
    const int *out_map;       /* NULL, or output i goes to out[~out_map[i]]
                                 where that is < 0, else to w[out_w +
                                 out_map[i]] (out[out_map[i]] without
                                 out_w)                                 */
    /* printing state */
    int cur;                  /* chunk being printed                     */
    int32_t *local;           /* node -> chunk where it is a named local */
    int32_t *cstamp, *cnt;    /* references counted for chunk cstamp     */
    fm_ex *seen;              /* nodes referenced in the current chunk   */
    int nseen;
    fm_ops ops;
    unsigned used;            /* USE_* of the chunk being printed        */
    int bad;                  /* a constant C cannot spell (inf, nan)    */
    int oom;                  /* an allocation failed (sticky)           */
} plan;

/* plan the function computing ex[0..n-1]; NULL and err on failure.
 * take_qdd: the expressions may read qdd, which the function then reads
 * from w after its own slots (p->qdd_w = p->nwork) */
plan *emit_plan_build(const fm_expool *x, const fm_ex *ex, int n,
                      int max_stmts, int take_qdd, const char *what,
                      fm_error *err);
void emit_plan_free(plan *p);
/* print statement s; label names an output entry (NULL: "out[i]");
 * adds to p->ops and p->used */
void emit_put_stmt(plan *p, FILE *f, const stmt *s, const char *indent,
                   const char *label);
/* start printing chunk c: count its references and load the values of
 * earlier chunks that it uses more than once into named locals */
void emit_chunk_begin(plan *p, FILE *f, int c, const char *indent);
/* calloc, or NULL and err (FM_FAIL) when out of memory */
void *emit_calloc(size_t n, size_t size, fm_error *err);

#endif
