/* stock_mesh.c: the material's surface as a closed binary STL, by Surface
 * Nets on the dexel lattice.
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
 * The lattice is swept in z layers keeping two layers of nodes and cells,
 * so memory stays O(nx ny) whatever the resolution.
 */
#include "mill/stock_impl.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* the sweep state: node layers (padded: index 0 and n+1 are empty) and
 * cell layers (index I spans nodes I, I+1) */
typedef struct mesher {
    const fm_stock *s;
    FILE *f;
    int nx, ny, nz;
    int px, py;          /* padded node counts nx+2, ny+2 */
    unsigned char *occ[2];    /* node layers K and K+1 */
    float (*cv[2])[3];        /* cell layers K-1 and K: vertices */
    int *zcur;           /* per z-ray: first interval not below the layer */
    unsigned long ntri;
} mesher;

/* coordinate of padded node index I along axis a */
static double node_x(const fm_stock *s, int a, int I)
{
    return s->lo[a] + (I - 0.5) * s->d[a];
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
    for (int j = 0; j < m->ny; j++) {
        for (int i = 0; i < m->nx; i++) {
            const fm_ray *r = ray_at(s, 2, i, j);
            int *cur = &m->zcur[(size_t)i + (size_t)m->nx * j];
            const double *v = fm_ray_cv(r);
            while (*cur < r->n && v[2 * *cur + 1] <= z)
                (*cur)++;
            unsigned char *p = o + (size_t)(j + 1) * m->px + i + 1;
            if (*cur < r->n && v[2 * *cur] <= z)
                (*p)++;
            *p = *p >= 2;
        }
    }
}

/* the crossing along axis a between padded nodes N and N + e_a, whose
 * occupancies are in0 and in1 (different) */
static double crossing(const fm_stock *s, int a, const int N[3], int in0)
{
    const fm_family *f = &s->fam[a];
    double x0 = node_x(s, a, N[a]), x1 = node_x(s, a, N[a] + 1);
    const fm_ray *r = ray_at(s, a, N[f->u] - 1, N[f->v] - 1);
    const double *v = fm_ray_cv(r);
    // leaving material: an interval end; entering: a start
    for (int m = in0 ? 1 : 0; m < 2 * r->n; m += 2)
        if (v[m] >= x0 && v[m] <= x1)
            return v[m];
    return 0.5 * (x0 + x1);
}

/* the vertex of padded cell (I, J, K) into p; needs node layers K, K+1 */
static void cell_vertex(mesher *m, int I, int J, int K, float p[3])
{
    const fm_stock *s = m->s;
    double sum[3] = {0, 0, 0};
    int cnt = 0;
    // occupancy of corner (di, dj, dk)
#define OCC(di, dj, dk) m->occ[dk][(size_t)(J + (dj)) * m->px + I + (di)]
    // most cells are all inside or all outside: no vertex
    int nin = OCC(0, 0, 0) + OCC(1, 0, 0) + OCC(0, 1, 0) + OCC(1, 1, 0) +
              OCC(0, 0, 1) + OCC(1, 0, 1) + OCC(0, 1, 1) + OCC(1, 1, 1);
    if (nin == 0 || nin == 8)
        return;
    for (int a = 0; a < 3; a++) {
        for (int e = 0; e < 4; e++) {
            int d[3];
            d[a] = 0;
            d[(a + 1) % 3] = e & 1;
            d[(a + 2) % 3] = e >> 1;
            int in0 = OCC(d[0], d[1], d[2]);
            int in1 = a == 0   ? OCC(1, d[1], d[2])
                      : a == 1 ? OCC(d[0], 1, d[2])
                               : OCC(d[0], d[1], 1);
            if (in0 == in1)
                continue;
            int N[3] = {I + d[0], J + d[1], K + d[2]};
            double q[3];
            for (int b = 0; b < 3; b++)
                q[b] = node_x(s, b, N[b]);
            q[a] = crossing(s, a, N, in0);
            for (int b = 0; b < 3; b++)
                sum[b] += q[b];
            cnt++;
        }
    }
#undef OCC
    for (int b = 0; b < 3; b++)
        p[b] = cnt ? (float)(sum[b] / cnt) : (float)node_x(s, b,
                                                           (int[]){I, J, K}[b]);
}

/* x as 4 little-endian bytes */
static void put_f32(unsigned char *b, float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    for (int k = 0; k < 4; k++)
        b[k] = (unsigned char)(u >> (8 * k));
}

/* one STL triangle */
static void put_tri(mesher *m, const float *a, const float *b, const float *c)
{
    double e1[3], e2[3], n[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)b[k] - a[k];
        e2[k] = (double)c[k] - a[k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    unsigned char buf[50];
    for (int k = 0; k < 3; k++) {
        put_f32(buf + 4 * k, len > 0 ? (float)(n[k] / len) : 0.0f);
        put_f32(buf + 12 + 4 * k, a[k]);
        put_f32(buf + 24 + 4 * k, b[k]);
        put_f32(buf + 36 + 4 * k, c[k]);
    }
    buf[48] = buf[49] = 0;
    fwrite(buf, 1, sizeof buf, m->f);
    m->ntri++;
}

/* the quad of one sign-changing edge, corners in the order that makes its
 * normal +axis, reversed when the material lies on the + side */
static void put_quad(mesher *m, const float *q0, const float *q1,
                     const float *q2, const float *q3, int flip)
{
    if (flip) {
        put_tri(m, q0, q3, q2);
        put_tri(m, q0, q2, q1);
    } else {
        put_tri(m, q0, q1, q2);
        put_tri(m, q0, q2, q3);
    }
}

/* the surface, swept in z layers, then the triangle count in the header */
int fm_stock_write_stl(const fm_stock *s, FILE *f, fm_error *err)
{
    mesher m;
    memset(&m, 0, sizeof m);
    m.s = s;
    m.f = f;
    m.nx = s->n[0], m.ny = s->n[1], m.nz = s->n[2];
    m.px = m.nx + 2, m.py = m.ny + 2;
    size_t nn = (size_t)m.px * m.py, nc = (size_t)(m.nx + 1) * (m.ny + 1);
    for (int k = 0; k < 2; k++) {
        m.occ[k] = malloc(nn);
        m.cv[k] = malloc(sizeof(float[3]) * nc);
    }
    m.zcur = calloc((size_t)m.nx * m.ny, sizeof(int));
    if (!m.occ[0] || !m.occ[1] || !m.cv[0] || !m.cv[1] || !m.zcur) {
        fm_error_set(err, FM_FAIL, "stl: out of memory");
        goto fail;
    }
    unsigned char head[84];
    memset(head, 0, sizeof head);
    snprintf((char *)head, 80, "flexmill workpiece, tri-dexel spacing %g m",
             s->h);
    long start = ftell(f);
    if (start < 0 || fwrite(head, 1, 84, f) != 84) {
        fm_error_set(err, FM_FAIL, "stl: cannot write (need a seekable file)");
        goto fail;
    }
    int px = m.px, cw = m.nx + 1;
    node_layer(&m, 0, m.occ[1]);
    for (int K = 0; K <= m.nz; K++) {
        // node layers K (occ[0]) and K+1 (occ[1]); cell layers K-1, K
        unsigned char *t = m.occ[0];
        m.occ[0] = m.occ[1];
        m.occ[1] = t;
        node_layer(&m, K + 1, m.occ[1]);
        float(*tc)[3] = m.cv[0];
        m.cv[0] = m.cv[1];
        m.cv[1] = tc;
        float(*prev)[3] = m.cv[0], (*cur)[3] = m.cv[1];
        for (int J = 0; J <= m.ny; J++)
            for (int I = 0; I <= m.nx; I++)
                cell_vertex(&m, I, J, K, cur[(size_t)J * cw + I]);
        const unsigned char *o0 = m.occ[0], *o1 = m.occ[1];
#define CV(L, I, J) L[(size_t)(J) * cw + (I)]
        for (int J = 1; J <= m.ny; J++) {
            for (int I = 1; I <= m.nx; I++) {
                size_t n0 = (size_t)J * px + I;
                // z-edge from node layer K to K+1: u = x, v = y
                if (o0[n0] != o1[n0])
                    put_quad(&m, CV(cur, I - 1, J - 1), CV(cur, I, J - 1),
                             CV(cur, I, J), CV(cur, I - 1, J), o1[n0]);
                if (K < 1)
                    continue;
                // x-edge in node layer K: u = y, v = z
                if (o0[n0] != o0[n0 + 1])
                    put_quad(&m, CV(prev, I, J - 1), CV(prev, I, J),
                             CV(cur, I, J), CV(cur, I, J - 1), o0[n0 + 1]);
                // y-edge in node layer K: u = z, v = x
                if (o0[n0] != o0[n0 + px])
                    put_quad(&m, CV(prev, I - 1, J), CV(cur, I - 1, J),
                             CV(cur, I, J), CV(prev, I, J), o0[n0 + px]);
            }
            // the x-edge from the last pad column is found from I = nx
            // above; those from column 0 (pad) into node 1:
            if (K >= 1) {
                size_t n0 = (size_t)J * px;
                if (o0[n0] != o0[n0 + 1])
                    put_quad(&m, CV(prev, 0, J - 1), CV(prev, 0, J),
                             CV(cur, 0, J), CV(cur, 0, J - 1), o0[n0 + 1]);
            }
        }
        if (K >= 1) {
            // y-edges from the pad row 0 into row 1
            for (int I = 1; I <= m.nx; I++) {
                size_t n0 = (size_t)I;
                if (o0[n0] != o0[n0 + px])
                    put_quad(&m, CV(prev, I - 1, 0), CV(cur, I - 1, 0),
                             CV(cur, I, 0), CV(prev, I, 0), o0[n0 + px]);
            }
        }
#undef CV
    }
    if (ferror(f)) {
        fm_error_set(err, FM_FAIL, "stl: write failed");
        goto fail;
    }
    if (m.ntri > 0xffffffffUL) {
        fm_error_set(err, FM_FAIL, "stl: %lu triangles exceed the format",
                     m.ntri);
        goto fail;
    }
    unsigned char cnt[4];
    for (int k = 0; k < 4; k++)
        cnt[k] = (unsigned char)(m.ntri >> (8 * k));
    if (fseek(f, start + 80, SEEK_SET) != 0 || fwrite(cnt, 1, 4, f) != 4 ||
        fseek(f, 0, SEEK_END) != 0) {
        fm_error_set(err, FM_FAIL, "stl: cannot write the triangle count");
        goto fail;
    }
    for (int k = 0; k < 2; k++) {
        free(m.occ[k]);
        free(m.cv[k]);
    }
    free(m.zcur);
    return 0;
fail:
    for (int k = 0; k < 2; k++) {
        free(m.occ[k]);
        free(m.cv[k]);
    }
    free(m.zcur);
    return -1;
}
