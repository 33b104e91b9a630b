/* stock_mesh.c: the material's surface as a closed triangle mesh, by
 * Surface Nets on the dexel lattice, with flat patches merged.
 *
 * Lattice nodes are the cell centres, so every lattice edge along a lies
 * on an a-ray.  A node is inside when at least two of the three rays
 * through it say so.  Every cell (cube of 8 nodes) with mixed corners gets
 * one vertex: the mean of the crossing points on its sign-changing edges,
 * each the exact dexel end on that edge (the edge midpoint when the vote
 * and the ray disagree).  Every sign-changing edge gets one quad joining
 * the vertices of its four cells, turned so that its normal points from
 * the inside node to the outside one.  One layer of empty nodes pads the
 * lattice, so the surface closes: each edge of the mesh has one triangle
 * on each side (two cells touching along an edge only may share an edge
 * between four triangles).
 *
 * Flat patches.  A cell is flat along a when its only sign-changing edges
 * are its four a-edges, all entering material the same way, all crossing
 * at the same value c: its vertex is then exactly (c, centre, centre), the
 * cell's centre across a.  A quad whose four cells are flat along its own
 * axis with the same c and the same deviation lies in that plane, and so
 * does any rectangle of such quads.  Rectangles are grown greedily (z
 * quads within a z layer; x and y quads as strips along z that merge
 * side by side when they end together) and written as one fan from the
 * rectangle's centre to every lattice vertex on its border.  The border
 * keeps all its vertices, which the neighbouring quads use: no T-junction,
 * the mesh stays closed, and its edges are the unmerged mesh's edges.
 * Every vertex of a flat cell is computed by one function (flat_pos), so a
 * vertex shared by a patch and a plain quad is bit-identical.
 *
 * The lattice is swept in z layers keeping two layers of nodes and cells;
 * besides the triangles, memory stays O(nx ny).
 */
#include "mill/mesh.h"
#include "mill/stock_impl.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* the vertex of one cell: position, deviation, and whether it is flat */
typedef struct cellv {
    float p[3];
    float dev;
    signed char flat; /* -1, or 2 axis + (1 if the node below is inside) */
} cellv;

/* a quad that may join a patch: its plane, deviation and orientation */
typedef struct qkey {
    float val, dev;
    int layer;    /* K + 1 of the node layer that found it (0: none) */
    unsigned char on, flip; /* on: 1 mergeable, 2 taken by a patch */
} qkey;

/* indices of a family's mergeable quads in one layer, or of its open
 * strips, in the order found */
typedef struct qlist {
    size_t *idx;
    size_t n;
} qlist;

/* an x- or y-quad strip growing along z */
typedef struct strip {
    qkey k;
    int k0;       /* first node layer */
    unsigned char open, closing;
} strip;

/* the sweep state: node layers (padded: index 0 and n+1 are empty) and
 * cell layers (index I spans nodes I, I+1) */
typedef struct mesher {
    const fm_stock *s, *ideal;
    double tol;
    fm_mesh *out;
    int nomem;
    int nx, ny, nz;
    int px, py;            /* padded node counts nx+2, ny+2 */
    int cw;                /* cells per row, nx+1 */
    unsigned char *occ[2]; /* node layers K and K+1 */
    cellv *cl[2];          /* cell layers K-1 and K */
    int *zcur;             /* per z-ray: first interval not below the layer */
    double *znext;         /* per z-ray: the z where its vote next changes */
    unsigned char *zin;    /* per z-ray: its vote until then */
    int K;                 /* the node layer being swept */
    qkey *q[3];            /* mergeable quads of each axis, by position */
    qlist found[3];        /* those of the current layer */
    strip *st[2];          /* strips of x- and y-quads, by position */
    qlist open[2], next[2];/* open strips, and the next layer's */
    size_t *closing;       /* scratch: strips that end */
} mesher;

//---- the lattice ----

/* coordinate of padded node index I along axis a */
static double node_x(const fm_stock *s, int a, int I)
{
    return s->lo[a] + (I - 0.5) * s->d[a];
}

/* centre of padded cell C along axis b (between nodes C and C+1) */
static float cell_centre(const fm_stock *s, int b, int C)
{
    return (float)(0.5 * (node_x(s, b, C) + node_x(s, b, C + 1)));
}

/* the ray of family a at (iu, iv) */
static const fm_ray *ray_at(const fm_stock *s, int a, int iu, int iv)
{
    const fm_family *f = &s->fam[a];
    return fm_fam_ray(f, (size_t)iu + (size_t)f->nu * (size_t)iv);
}

/* the votes of one x-ray (or y-ray) for the nodes it passes, added to
 * occ at stride apart */
static void vote_row(const fm_stock *s, int a, const fm_ray *r,
                     unsigned char *occ, size_t stride)
{
    const double *v = fm_ray_cv(r);
    int m = 0;
    for (int i = 0; i < s->n[a]; i++) {
        double x = s->c[a][i];
        while (m < r->n && v[2 * m + 1] <= x)
            m++;
        if (m == r->n)
            break;
        if (v[2 * m] <= x)
            occ[(size_t)i * stride]++;
    }
}

/* occupancy of padded node layer K into o: 1 inside, 0 outside */
static void node_layer(mesher *m, int K, unsigned char *o)
{
    const fm_stock *s = m->s;
    memset(o, 0, (size_t)m->px * m->py);
    if (K < 1 || K > m->nz)
        return;
    int k = K - 1;
    double z = s->c[2][k];
    for (int j = 0; j < m->ny; j++)
        vote_row(s, 0, ray_at(s, 0, j, k), o + (size_t)(j + 1) * m->px + 1, 1);
    for (int i = 0; i < m->nx; i++)
        vote_row(s, 1, ray_at(s, 1, i, k), o + (size_t)m->px + 1 + i,
                 (size_t)m->px);
    // the z-rays' votes change only where a ray has an interval end: each
    // keeps its vote and the z of its next change, and only rays that pass
    // one are read (the rays are the larger part of memory)
    for (int j = 0; j < m->ny; j++) {
        for (int i = 0; i < m->nx; i++) {
            size_t k = (size_t)i + (size_t)m->nx * j;
            if (z >= m->znext[k]) {
                const fm_ray *r = ray_at(s, 2, i, j);
                int *cur = &m->zcur[k];
                const double *v = fm_ray_cv(r);
                while (*cur < r->n && v[2 * *cur + 1] <= z)
                    (*cur)++;
                int in = *cur < r->n && v[2 * *cur] <= z;
                m->zin[k] = (unsigned char)in;
                m->znext[k] = *cur == r->n ? INFINITY
                              : in         ? v[2 * *cur + 1]
                                           : v[2 * *cur];
            }
            unsigned char *p = o + (size_t)(j + 1) * m->px + i + 1;
            *p = *p + m->zin[k] >= 2;
        }
    }
}

/* the deviation of end k of ray r (family a at iu, iv) from the ideal's
 * same end (stock_compare.c's sign), NaN when the two rays do not pair */
static double end_deviation(const mesher *m, int a, int iu, int iv,
                            const fm_ray *r, int k)
{
    if (!m->ideal)
        return 0;
    const fm_ray *ri = ray_at(m->ideal, a, iu, iv);
    if (ri->n != r->n)
        return NAN;
    double va = fm_ray_cv(r)[k], vi = fm_ray_cv(ri)[k];
    return k & 1 ? va - vi : vi - va;
}

/* the crossing along axis a between padded nodes N and N + e_a, whose
 * occupancies are in0 and in1 (different), and its deviation */
static double crossing(const mesher *m, int a, const int N[3], int in0,
                       double *dev)
{
    const fm_stock *s = m->s;
    const fm_family *f = &s->fam[a];
    double x0 = node_x(s, a, N[a]), x1 = node_x(s, a, N[a] + 1);
    int iu = N[f->u] - 1, iv = N[f->v] - 1;
    const fm_ray *r = ray_at(s, a, iu, iv);
    const double *v = fm_ray_cv(r);
    // leaving material: an interval end; entering: a start
    for (int k = in0 ? 1 : 0; k < 2 * r->n; k += 2)
        if (v[k] >= x0 && v[k] <= x1) {
            *dev = end_deviation(m, a, iu, iv, r, k);
            return v[k];
        }
    *dev = NAN; // no dexel end: nothing to compare
    return 0.5 * (x0 + x1);
}

/* the vertex of a flat cell: c along a, the cell's centre across */
static void flat_pos(const fm_stock *s, int a, float c, const int C[3],
                     float p[3])
{
    for (int b = 0; b < 3; b++)
        p[b] = b == a ? c : cell_centre(s, b, C[b]);
}

/* the 12 edges of a cell: axis, and the corners they join, corner c at
 * offset (c & 1, c >> 1 & 1, c >> 2) from the cell's first node; axis by
 * axis, the other two offsets in order (a+1, a+2) = (0,0), (1,0), (0,1),
 * (1,1) */
static const unsigned char edge_axis[12] = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
static const unsigned char edge_c0[12] = {0, 2, 4, 6, 0, 4, 1, 5, 0, 1, 2, 3};

/* the vertex of padded cell (I, J, K) into cv; needs node layers K, K+1 */
static void cell_vertex(mesher *m, int I, int J, int K, cellv *cv)
{
    const fm_stock *s = m->s;
    cv->flat = -1;
    // occupancy of corner c
    unsigned char occ[8];
    size_t o = (size_t)J * m->px + I;
    for (int dk = 0; dk < 2; dk++) {
        const unsigned char *l = m->occ[dk] + o;
        occ[4 * dk] = l[0];
        occ[4 * dk + 1] = l[1];
        occ[4 * dk + 2] = l[m->px];
        occ[4 * dk + 3] = l[m->px + 1];
    }
    // most cells are all inside or all outside: no vertex
    int nin = occ[0] + occ[1] + occ[2] + occ[3] + occ[4] + occ[5] + occ[6] +
              occ[7];
    if (nin == 0 || nin == 8)
        return;
    double sum[3] = {0, 0, 0}, dsum = 0, first = 0;
    int cnt = 0, dcnt = 0, axes = 0, dirs = 0, same = 1;
    for (int e = 0; e < 12; e++) {
        int a = edge_axis[e], c0 = edge_c0[e], in0 = occ[c0];
        if (in0 == occ[c0 | 1 << a])
            continue;
        int N[3] = {I + (c0 & 1), J + (c0 >> 1 & 1), K + (c0 >> 2)};
        double q[3], dev;
        for (int b = 0; b < 3; b++)
            q[b] = node_x(s, b, N[b]);
        q[a] = crossing(m, a, N, in0, &dev);
        for (int b = 0; b < 3; b++)
            sum[b] += q[b];
        if (cnt == 0)
            first = q[a];
        same &= q[a] == first;
        axes |= 1 << a;
        dirs |= 1 << in0;
        if (!isnan(dev))
            dsum += dev, dcnt++;
        cnt++;
    }
    double dev = dcnt ? dsum / dcnt : NAN;
    cv->dev = fabs(dev) <= m->tol ? 0.0f : (float)dev;
    int C[3] = {I, J, K};
    int a = axes == 1 ? 0 : axes == 2 ? 1 : axes == 4 ? 2 : -1;
    if (a >= 0 && cnt == 4 && dirs != 3 && same) {
        cv->flat = (signed char)(2 * a + (dirs == 2));
        flat_pos(s, a, (float)first, C, cv->p);
        return;
    }
    for (int b = 0; b < 3; b++)
        cv->p[b] = (float)(sum[b] / cnt);
}

//---- output: the triangle soup ----

/* one triangle, corners a, b, c with their deviations */
static void put_tri(mesher *m, const float *a, const float *b, const float *c,
                    float da, float db, float dc)
{
    fm_mesh *o = m->out;
    if (m->nomem)
        return;
    if (o->ntri == o->cap) {
        long cap = o->cap ? 2 * o->cap : 4096;
        float(*pt)[3] = realloc(o->pt, sizeof *pt * 3 * (size_t)cap);
        if (pt)
            o->pt = pt;
        float *dev = NULL;
        if (pt && m->ideal && (dev = realloc(o->dev, sizeof *dev * 3 * (size_t)cap)))
            o->dev = dev;
        if (!pt || (m->ideal && !dev)) {
            m->nomem = 1;
            return;
        }
        o->cap = cap;
    }
    size_t k = 3 * (size_t)o->ntri++;
    memcpy(o->pt[k], a, sizeof o->pt[k]);
    memcpy(o->pt[k + 1], b, sizeof o->pt[k]);
    memcpy(o->pt[k + 2], c, sizeof o->pt[k]);
    if (o->dev) {
        o->dev[k] = da;
        o->dev[k + 1] = db;
        o->dev[k + 2] = dc;
    }
}

/* the quad of one sign-changing edge, corners in the order that makes its
 * normal +axis, reversed when the material lies on the + side */
static void put_quad(mesher *m, const cellv *q0, const cellv *q1,
                     const cellv *q2, const cellv *q3, int flip)
{
    m->out->quads++;
    if (flip) {
        put_tri(m, q0->p, q3->p, q2->p, q0->dev, q3->dev, q2->dev);
        put_tri(m, q0->p, q2->p, q1->p, q0->dev, q2->dev, q1->dev);
    } else {
        put_tri(m, q0->p, q1->p, q2->p, q0->dev, q1->dev, q2->dev);
        put_tri(m, q0->p, q2->p, q3->p, q0->dev, q2->dev, q3->dev);
    }
}

//---- flat patches ----

/* the key of a quad of axis a from its four cells, or on = 0 when it
 * cannot join a patch */
static qkey quad_key(int a, const cellv *c0, const cellv *c1,
                     const cellv *c2, const cellv *c3, int flip)
{
    qkey k = {0, 0, 0, 0, 0};
    int code = 2 * a + !flip; /* the node below inside: material at -a */
    const cellv *c[4] = {c0, c1, c2, c3};
    for (int i = 0; i < 4; i++) {
        if (c[i]->flat != code)
            return k;
        // bit-equal plane and deviation (NaN deviations pair up)
        if (i && (memcmp(&c[i]->p[a], &c0->p[a], sizeof(float)) ||
                  memcmp(&c[i]->dev, &c0->dev, sizeof(float))))
            return k;
    }
    k.val = c0->p[a];
    k.dev = c0->dev;
    k.on = 1;
    k.flip = (unsigned char)flip;
    return k;
}

/* 1 if two mergeable quads have one key */
static int same_key(const qkey *x, const qkey *y)
{
    return x->on && y->on && x->flip == y->flip &&
           !memcmp(&x->val, &y->val, sizeof x->val) &&
           !memcmp(&x->dev, &y->dev, sizeof x->dev);
}

/* the vertex of flat cell (cu, cv) in the (u, v) = (a+1, a+2) plane */
static void patch_vertex(const mesher *m, int a, const qkey *k, int cu,
                         int cv, cellv *out)
{
    int C[3];
    C[(a + 1) % 3] = cu;
    C[(a + 2) % 3] = cv;
    C[a] = 0; /* unused: the plane is k->val */
    flat_pos(m->s, a, k->val, C, out->p);
    out->dev = k->dev;
}

/* the rectangle of axis-a quads whose cells span [u0, u1] x [v0, v1]
 * (cell indices across a): a fan from its centre to every border vertex,
 * or plain quads where that would not save triangles */
static void put_patch(mesher *m, int a, const qkey *k, int u0, int u1,
                      int v0, int v1)
{
    int w = u1 - u0, h = v1 - v0;
    cellv c[4];
    if (w < 2 || h < 2) {
        for (int cv = v0 + 1; cv <= v1; cv++)
            for (int cu = u0 + 1; cu <= u1; cu++) {
                patch_vertex(m, a, k, cu - 1, cv - 1, &c[0]);
                patch_vertex(m, a, k, cu, cv - 1, &c[1]);
                patch_vertex(m, a, k, cu, cv, &c[2]);
                patch_vertex(m, a, k, cu - 1, cv, &c[3]);
                put_quad(m, &c[0], &c[1], &c[2], &c[3], k->flip);
            }
        return;
    }
    m->out->quads += (long)w * h;
    m->out->quads_merged += (long)w * h;
    m->out->patches++;
    // the centre, in the plane; then the border counter-clockwise in
    // (u, v), which is +a, reversed when the material lies on the + side
    int u = (a + 1) % 3, v = (a + 2) % 3;
    cellv ctr;
    ctr.p[a] = k->val;
    ctr.p[u] = (float)(0.5 * ((double)cell_centre(m->s, u, u0) +
                              cell_centre(m->s, u, u1)));
    ctr.p[v] = (float)(0.5 * ((double)cell_centre(m->s, v, v0) +
                              cell_centre(m->s, v, v1)));
    ctr.dev = k->dev;
    int n = 2 * (w + h), cu = u0, cvv = v0;
    cellv prev, cur;
    patch_vertex(m, a, k, cu, cvv, &prev);
    for (int i = 0; i < n; i++) {
        if (i < w)
            cu++;
        else if (i < w + h)
            cvv++;
        else if (i < 2 * w + h)
            cu--;
        else
            cvv--;
        patch_vertex(m, a, k, cu, cvv, &cur);
        if (k->flip)
            put_tri(m, ctr.p, cur.p, prev.p, ctr.dev, cur.dev, prev.dev);
        else
            put_tri(m, ctr.p, prev.p, cur.p, ctr.dev, prev.dev, cur.dev);
        prev = cur;
    }
}

/* 1 if the quad at q is mergeable in the current layer with key k */
static int joins(const mesher *m, const qkey *q, const qkey *k)
{
    return q->layer == m->K + 1 && q->on == 1 && same_key(q, k);
}

/* the layer's z-quads that may merge: greedy rectangles, row by row */
static void merge_z(mesher *m)
{
    size_t cw = (size_t)m->cw;
    qkey *qz = m->q[2];
    for (size_t f = 0; f < m->found[2].n; f++) {
        size_t i0 = m->found[2].idx[f];
        if (qz[i0].on != 1)
            continue;
        qkey k = qz[i0];
        int I = (int)(i0 % cw), J = (int)(i0 / cw), I1 = I, J1 = J;
        while (I1 < m->nx && joins(m, &qz[(size_t)J * cw + I1 + 1], &k))
            I1++;
        for (int ok = 1; ok && J1 < m->ny;) {
            for (int i = I; i <= I1 && ok; i++)
                ok = joins(m, &qz[(size_t)(J1 + 1) * cw + i], &k);
            J1 += ok;
        }
        for (int j = J; j <= J1; j++)
            for (int i = I; i <= I1; i++)
                qz[(size_t)j * cw + i].on = 2;
        // z-quad (I, J) spans cells I-1..I in x and J-1..J in y
        put_patch(m, 2, &k, I - 1, I1, J - 1, J1);
    }
}

/* order of strips side by side: along J for x-quads (a = 0: index J cw +
 * I, slot I), along I for y-quads (slot J) */
static size_t strip_order(const mesher *m, int a, size_t i)
{
    size_t cw = (size_t)m->cw;
    return a == 0 ? (i % cw) * (size_t)(m->ny + 1) + i / cw : i;
}

// the strip of order key (strip_order inverted: i / cw <= ny)
static size_t strip_index(const mesher *m, int a, size_t key)
{
    size_t cw = (size_t)m->cw, rows = (size_t)(m->ny + 1);
    return a == 0 ? (key % rows) * cw + key / rows : key;
}

static int cmp_size(const void *x, const void *y)
{
    size_t p = *(const size_t *)x, q = *(const size_t *)y;
    return p < q ? -1 : p > q;
}

/* the strips of x-quads (a = 0: slot I, strips side by side along J) or
 * y-quads (a = 1: slot J, side by side along I) after node layer K: those
 * that end close, side by side ones that ended together as one rectangle,
 * and the layer's quads open or extend strips.  flush: close every strip
 * (after the last layer). */
static void merge_strips(mesher *m, int a, int K, int flush)
{
    size_t cw = (size_t)m->cw, nc = 0;
    strip *st = m->st[a];
    const qkey *q = m->q[a];
    qlist *open = &m->open[a], *next = &m->next[a];
    next->n = 0;
    for (size_t f = 0; f < open->n; f++) {
        size_t i = open->idx[f];
        if (!flush && q[i].layer == K + 1 && same_key(&st[i].k, &q[i]))
            next->idx[next->n++] = i;
        else
            m->closing[nc++] = i;
    }
    // side by side strips that started together end as one rectangle
    // (the sort is over the few strips that end in this layer)
    // (sorted by their order keys: qsort takes no context, and a static
    // one would race between threads meshing at once)
    for (size_t c = 0; c < nc; c++)
        m->closing[c] = strip_order(m, a, m->closing[c]);
    qsort(m->closing, nc, sizeof *m->closing, cmp_size);
    for (size_t c = 0; c < nc; c++)
        m->closing[c] = strip_index(m, a, m->closing[c]);
    size_t step = a == 0 ? cw : 1; /* index of the neighbour across */
    for (size_t c = 0; c < nc;) {
        size_t i0 = m->closing[c], c1 = c;
        while (c1 + 1 < nc && m->closing[c1 + 1] == m->closing[c1] + step &&
               st[m->closing[c1 + 1]].k0 == st[i0].k0 &&
               same_key(&st[m->closing[c1 + 1]].k, &st[i0].k))
            c1++;
        int t0 = a == 0 ? (int)(i0 / cw) : (int)(i0 % cw);
        int t1 = t0 + (int)(c1 - c);
        // quads t0..t1 across, node layers k0..K-1 along z; an x-quad
        // (J, K) spans cells J-1..J in y and K-1..K in z (u = y, v = z);
        // a y-quad (I, K) spans K-1..K in z and I-1..I in x (u = z, v = x)
        if (a == 0)
            put_patch(m, 0, &st[i0].k, t0 - 1, t1, st[i0].k0 - 1, K - 1);
        else
            put_patch(m, 1, &st[i0].k, st[i0].k0 - 1, K - 1, t0 - 1, t1);
        for (size_t e = c; e <= c1; e++)
            st[m->closing[e]].open = 0;
        c = c1 + 1;
    }
    // the layer's quads that no strip continues open one
    for (size_t f = 0; !flush && f < m->found[a].n; f++) {
        size_t i = m->found[a].idx[f];
        if (st[i].open)
            continue;
        st[i].open = 1;
        st[i].k = q[i];
        st[i].k0 = K;
        next->idx[next->n++] = i;
    }
    qlist t = *open;
    *open = *next;
    *next = t;
}

//---- the sweep ----

/* a quad of axis a at position idx: into the layer's mergeable set, or
 * out now */
static void quad(mesher *m, int a, size_t idx, const cellv *c0,
                 const cellv *c1, const cellv *c2, const cellv *c3, int flip)
{
    qkey k = quad_key(a, c0, c1, c2, c3, flip);
    if (!k.on) {
        put_quad(m, c0, c1, c2, c3, flip);
        return;
    }
    k.layer = m->K + 1;
    m->q[a][idx] = k;
    m->found[a].idx[m->found[a].n++] = idx;
}

/* 1 if the 9 bytes at p all hold v (0 or 1): 8 cells or nodes in a row
 * without a change */
static inline int run9(const unsigned char *p, uint64_t v)
{
    uint64_t x, y;
    memcpy(&x, p, 8);
    memcpy(&y, p + 1, 8);
    return x == v && y == v;
}
static inline int run8(const unsigned char *p, uint64_t v)
{
    uint64_t x;
    memcpy(&x, p, 8);
    return x == v;
}
#define FM_ONES 0x0101010101010101ull

static void mesher_free(mesher *m)
{
    for (int k = 0; k < 2; k++) {
        free(m->occ[k]);
        free(m->cl[k]);
    }
    free(m->zcur);
    free(m->znext);
    free(m->zin);
    for (int a = 0; a < 3; a++) {
        free(m->q[a]);
        free(m->found[a].idx);
    }
    for (int a = 0; a < 2; a++) {
        free(m->st[a]);
        free(m->open[a].idx);
        free(m->next[a].idx);
    }
    free(m->closing);
}

/* the surface, swept in z layers */
int fm_stock_mesh(const fm_stock *s, const fm_stock *ideal, double dev_tol,
                  fm_mesh *mesh, fm_error *err)
{
    memset(mesh, 0, sizeof *mesh);
    if (ideal) {
        for (int a = 0; a < 3; a++)
            if (ideal->n[a] != s->n[a] ||
                fabs(ideal->lo[a] - s->lo[a]) > FM_STOCK_EPS ||
                fabs(ideal->d[a] - s->d[a]) > FM_STOCK_EPS) {
                fm_error_set(err, FM_BADINPUT, "mesh: the ideal workpiece "
                             "has another grid along %c", "xyz"[a]);
                return FM_BADINPUT;
            }
    }
    mesher m;
    memset(&m, 0, sizeof m);
    m.s = s;
    m.ideal = ideal;
    m.tol = dev_tol > 0 ? dev_tol : 0;
    m.out = mesh;
    m.nx = s->n[0], m.ny = s->n[1], m.nz = s->n[2];
    m.px = m.nx + 2, m.py = m.ny + 2, m.cw = m.nx + 1;
    size_t nn = (size_t)m.px * m.py, nc = (size_t)m.cw * (m.ny + 1);
    for (int k = 0; k < 2; k++) {
        m.occ[k] = malloc(nn);
        m.cl[k] = malloc(sizeof(cellv) * nc);
    }
    size_t nzr = (size_t)m.nx * m.ny;
    m.zcur = calloc(nzr, sizeof(int));
    m.znext = malloc(sizeof(double) * nzr);
    m.zin = calloc(nzr, 1);
    int ok = m.occ[0] && m.occ[1] && m.cl[0] && m.cl[1] && m.zcur &&
             m.znext && m.zin;
    for (size_t k = 0; ok && k < nzr; k++)
        m.znext[k] = -INFINITY; /* read every ray at the first layer */
    for (int a = 0; a < 3; a++) {
        ok &= (m.q[a] = calloc(nc, sizeof(qkey))) != NULL;
        ok &= (m.found[a].idx = malloc(sizeof(size_t) * nc)) != NULL;
    }
    for (int a = 0; a < 2; a++) {
        ok &= (m.st[a] = calloc(nc, sizeof(strip))) != NULL;
        ok &= (m.open[a].idx = malloc(sizeof(size_t) * nc)) != NULL;
        ok &= (m.next[a].idx = malloc(sizeof(size_t) * nc)) != NULL;
    }
    ok &= (m.closing = malloc(sizeof(size_t) * nc)) != NULL;
    if (!ok) {
        mesher_free(&m);
        fm_error_set(err, FM_FAIL, "mesh: out of memory");
        return FM_FAIL;
    }
    int px = m.px, cw = m.cw;
    node_layer(&m, 0, m.occ[1]);
    for (int K = 0; K <= m.nz && !m.nomem; K++) {
        m.K = K;
        // node layers K (occ[0]) and K+1 (occ[1]); cell layers K-1, K
        unsigned char *t = m.occ[0];
        m.occ[0] = m.occ[1];
        m.occ[1] = t;
        node_layer(&m, K + 1, m.occ[1]);
        cellv *tc = m.cl[0];
        m.cl[0] = m.cl[1];
        m.cl[1] = tc;
        const cellv *prev = m.cl[0], *cur = m.cl[1];
        const unsigned char *o0 = m.occ[0], *o1 = m.occ[1];
        // the vertices of the mixed cells; eight uniform cells in a row
        // (their 4 x 9 corner nodes alike) are skipped at once
        for (int J = 0; J <= m.ny; J++) {
            const unsigned char *r0 = o0 + (size_t)J * px, *r1 = r0 + px;
            const unsigned char *r2 = o1 + (size_t)J * px, *r3 = r2 + px;
            for (int I = 0; I <= m.nx;) {
                uint64_t v = r0[I] ? FM_ONES : 0;
                if (I + 9 <= px && run9(r0 + I, v) && run9(r1 + I, v) &&
                    run9(r2 + I, v) && run9(r3 + I, v)) {
                    I += 8;
                    continue;
                }
                cell_vertex(&m, I, J, K, &m.cl[1][(size_t)J * cw + I]);
                I++;
            }
        }
        for (int a = 0; a < 3; a++)
            m.found[a].n = 0;
#define CV(L, I, J) (&(L)[(size_t)(J) * cw + (I)])
#define AT(I, J) ((size_t)(J) * cw + (I))
        for (int J = 1; J <= m.ny; J++) {
            const unsigned char *r0 = o0 + (size_t)J * px;
            for (int I = 1; I <= m.nx; I++) {
                // no edge changes sign around eight nodes in a row alike
                uint64_t v = r0[I] ? FM_ONES : 0;
                if (I + 9 <= px && run9(r0 + I, v) &&
                    run8(o1 + (size_t)J * px + I, v) &&
                    (K < 1 || run8(r0 + px + I, v))) {
                    I += 7;
                    continue;
                }
                size_t n0 = (size_t)J * px + I;
                // z-edge from node layer K to K+1: u = x, v = y
                if (o0[n0] != o1[n0])
                    quad(&m, 2, AT(I, J), CV(cur, I - 1, J - 1),
                         CV(cur, I, J - 1), CV(cur, I, J), CV(cur, I - 1, J),
                         o1[n0]);
                if (K < 1)
                    continue;
                // x-edge in node layer K: u = y, v = z
                if (o0[n0] != o0[n0 + 1])
                    quad(&m, 0, AT(I, J), CV(prev, I, J - 1), CV(prev, I, J),
                         CV(cur, I, J), CV(cur, I, J - 1), o0[n0 + 1]);
                // y-edge in node layer K: u = z, v = x
                if (o0[n0] != o0[n0 + px])
                    quad(&m, 1, AT(I, J), CV(prev, I - 1, J),
                         CV(cur, I - 1, J), CV(cur, I, J), CV(prev, I, J),
                         o0[n0 + px]);
            }
            // the x-edge from the last pad column is found from I = nx
            // above; those from column 0 (pad) into node 1:
            if (K >= 1) {
                size_t n0 = (size_t)J * px;
                if (o0[n0] != o0[n0 + 1])
                    quad(&m, 0, AT(0, J), CV(prev, 0, J - 1), CV(prev, 0, J),
                         CV(cur, 0, J), CV(cur, 0, J - 1), o0[n0 + 1]);
            }
        }
        if (K >= 1) {
            // y-edges from the pad row 0 into row 1
            for (int I = 1; I <= m.nx; I++) {
                size_t n0 = (size_t)I;
                if (o0[n0] != o0[n0 + px])
                    quad(&m, 1, AT(I, 0), CV(prev, I - 1, 0),
                         CV(cur, I - 1, 0), CV(cur, I, 0), CV(prev, I, 0),
                         o0[n0 + px]);
            }
        }
#undef CV
#undef AT
        merge_z(&m);
        merge_strips(&m, 0, K, 0);
        merge_strips(&m, 1, K, 0);
    }
    merge_strips(&m, 0, m.nz + 1, 1);
    merge_strips(&m, 1, m.nz + 1, 1);
    mesher_free(&m);
    if (m.nomem) {
        fm_mesh_free(mesh);
        fm_error_set(err, FM_FAIL, "mesh: out of memory for the triangles");
        return FM_FAIL;
    }
    return FM_OK;
}

void fm_mesh_free(fm_mesh *mesh)
{
    free(mesh->pt);
    free(mesh->dev);
    memset(mesh, 0, sizeof *mesh);
}

/* the surface as a binary STL (the header names the spacing) */
int fm_stock_write_stl(const fm_stock *s, FILE *f, fm_error *err)
{
    fm_mesh mesh;
    if (fm_stock_mesh(s, NULL, 0, &mesh, err))
        return FM_FAIL;
    char title[80];
    snprintf(title, sizeof title, "flexmill workpiece, tri-dexel spacing %g m",
             s->h);
    int rc = fm_mesh_write_stl(&mesh, f, title, err);
    fm_mesh_free(&mesh);
    return rc;
}
