/* massprops.c: mass properties of uniform solids (massprops.h).
 *
 * A mesh's solid is the sum of the signed tetrahedra its triangles make
 * with a reference point: by the divergence theorem the sum is exact for
 * any closed surface, and the reference (the first vertex) only keeps
 * the terms small.  A closed surface's area vectors sum to zero, and its
 * first moment of area (the integral of x n^T dA) is its volume times
 * the identity: a surface that fails either is open, and would give the
 * volume of nothing it bounds, so it is refused rather than guessed (the
 * second test catches holes in opposite pairs, such as a tube's ends).
 */
#include "generator/massprops.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "generator/model_int.h"

//---- primitives and their composition ----

static void mp_diag(fm_massprops *p, double m, double xx, double yy,
                    double zz)
{
    memset(p, 0, sizeof *p);
    p->mass = m;
    p->I[0] = xx, p->I[1] = yy, p->I[2] = zz;
}

void fm_mp_box(double rho, const double s[3], fm_massprops *p)
{
    double m = rho * s[0] * s[1] * s[2];
    double x2 = s[0] * s[0], y2 = s[1] * s[1], z2 = s[2] * s[2];
    mp_diag(p, m, m * (y2 + z2) / 12, m * (x2 + z2) / 12,
            m * (x2 + y2) / 12);
}

void fm_mp_cylinder(double rho, double r, double len, fm_massprops *p)
{
    double m = rho * M_PI * r * r * len;
    double t = m * (3 * r * r + len * len) / 12;
    mp_diag(p, m, t, t, m * r * r / 2);
}

void fm_mp_sphere(double rho, double r, fm_massprops *p)
{
    double m = rho * 4 * M_PI * r * r * r / 3;
    double t = 0.4 * m * r * r;
    mp_diag(p, m, t, t, t);
}

void fm_inertia_rotate(const double R[9], const double I[6], double out[6])
{
    double A[9] = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
    double B[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                for (int m = 0; m < 3; m++)
                    s += R[3 * i + k] * A[3 * k + m] * R[3 * j + m];
            B[3 * i + j] = s;
        }
    static const int at[6] = {0, 4, 8, 1, 2, 5};
    for (int k = 0; k < 6; k++)
        out[k] = B[at[k]];
}

void fm_mp_place(fm_massprops *p, const double xyz[3], const double rpy[3])
{
    double R[9], c[3];
    fm_rpy_to_rot(rpy, R);
    for (int i = 0; i < 3; i++) {
        c[i] = xyz[i];
        for (int k = 0; k < 3; k++)
            c[i] += R[3 * i + k] * p->com[k];
    }
    memcpy(p->com, c, sizeof c);
    double I[6];
    fm_inertia_rotate(R, p->I, I);
    memcpy(p->I, I, sizeof I);
}

// I += m times the inertia of a point at offset d (parallel axes)
static void add_offset(double I[6], double m, const double d[3])
{
    I[0] += m * (d[1] * d[1] + d[2] * d[2]);
    I[1] += m * (d[0] * d[0] + d[2] * d[2]);
    I[2] += m * (d[0] * d[0] + d[1] * d[1]);
    I[3] -= m * d[0] * d[1];
    I[4] -= m * d[0] * d[2];
    I[5] -= m * d[1] * d[2];
}

void fm_mp_add(fm_massprops *acc, const fm_massprops *p)
{
    double m = acc->mass + p->mass;
    if (!(m > 0))
        return;
    double c[3], da[3], dp[3], I[6];
    for (int i = 0; i < 3; i++) {
        c[i] = (acc->mass * acc->com[i] + p->mass * p->com[i]) / m;
        da[i] = acc->com[i] - c[i];
        dp[i] = p->com[i] - c[i];
    }
    for (int i = 0; i < 6; i++)
        I[i] = acc->I[i] + p->I[i];
    add_offset(I, acc->mass, da);
    add_offset(I, p->mass, dp);
    acc->mass = m;
    memcpy(acc->com, c, sizeof c);
    memcpy(acc->I, I, sizeof I);
}

//---- a mesh's solid ----

typedef struct macc {
    const double *scale;
    long ntri;
    double r[3];              /* the reference: the first vertex          */
    double v6;                /* 6 x the signed volume                    */
    double m1[3];             /* 24 x the first moments about r           */
    double m2[6];             /* 120 x the second moments about r         */
    double area[3];           /* 2 x the sum of the area vectors          */
    double atot;              /* 2 x the total area                       */
    double xn[9];             /* 6 x the first moment of area, x n^T      */
    double xntot;             /* 6 x its sum of magnitudes                */
    double lo[3], hi[3];      /* bounding box                             */
} macc;

// one triangle, coordinates as read (scaled here)
static void macc_tri(macc *a, const double *v0, const double *v1,
                     const double *v2)
{
    const double *in[3] = {v0, v1, v2};
    double p[3][3];
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++) {
            double x = in[k][i] * a->scale[i];
            if (a->ntri == 0 && k == 0) {
                a->r[i] = x;
                a->lo[i] = a->hi[i] = x;
            }
            a->lo[i] = fmin(a->lo[i], x);
            a->hi[i] = fmax(a->hi[i], x);
            p[k][i] = x - a->r[i];
        }
    a->ntri++;
    const double *x = p[0], *y = p[1], *z = p[2];
    double d = x[0] * (y[1] * z[2] - y[2] * z[1]) -
               x[1] * (y[0] * z[2] - y[2] * z[0]) +
               x[2] * (y[0] * z[1] - y[1] * z[0]);
    double s[3];
    a->v6 += d;
    for (int i = 0; i < 3; i++) {
        s[i] = x[i] + y[i] + z[i];
        a->m1[i] += d * s[i];
    }
    static const int ii[6] = {0, 1, 2, 0, 0, 1}, jj[6] = {0, 1, 2, 1, 2, 2};
    for (int k = 0; k < 6; k++) {
        int i = ii[k], j = jj[k];
        a->m2[k] += d * (x[i] * x[j] + y[i] * y[j] + z[i] * z[j] +
                         s[i] * s[j]);
    }
    double e[3] = {y[0] - x[0], y[1] - x[1], y[2] - x[2]};
    double f[3] = {z[0] - x[0], z[1] - x[1], z[2] - x[2]};
    double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2],
                   e[0] * f[1] - e[1] * f[0]};
    double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; i++) {
        a->area[i] += n[i];
        for (int j = 0; j < 3; j++)
            a->xn[3 * i + j] += s[i] * n[j];
    }
    a->atot += nn;
    a->xntot += sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) * nn;
}

// the faces' area vectors may cancel to this fraction of the total area:
// float coordinates shared by neighbouring faces cancel to rounding
#define MP_CLOSED_TOL 1e-5

static int macc_finish(const macc *a, const char *path, double rho,
                       fm_massprops *p, int *flipped, fm_error *err)
{
    if (a->ntri == 0) {
        fm_error_set(err, FM_BADINPUT, "%s: the mesh has no triangle", path);
        return FM_BADINPUT;
    }
    double open = sqrt(a->area[0] * a->area[0] + a->area[1] * a->area[1] +
                       a->area[2] * a->area[2]);
    if (!(open <= MP_CLOSED_TOL * a->atot)) {
        fm_error_set(err, FM_BADINPUT, "%s: the mesh is not closed (its "
                     "%ld triangles' area vectors sum to %.3g of their "
                     "area): it bounds no solid", path, a->ntri,
                     a->atot > 0 ? open / a->atot : 1.0);
        return FM_BADINPUT;
    }
    double gap = 0;
    for (int i = 0; i < 9; i++)
        gap = fmax(gap, fabs(a->xn[i] - (i % 4 == 0 ? a->v6 : 0)));
    if (!(gap <= MP_CLOSED_TOL * a->xntot)) {
        fm_error_set(err, FM_BADINPUT, "%s: the mesh is not closed (its "
                     "%ld triangles' first moment of area is no multiple "
                     "of the identity, off by %.3g of its size: holes in "
                     "opposite faces?): it bounds no solid", path, a->ntri,
                     a->xntot > 0 ? gap / a->xntot : 1.0);
        return FM_BADINPUT;
    }
    double box = 1;
    for (int i = 0; i < 3; i++)
        box *= fmax(a->hi[i] - a->lo[i], 0);
    double sign = a->v6 < 0 ? -1 : 1;
    double V = sign * a->v6 / 6;
    if (!(V > 1e-9 * box) || !isfinite(V)) {
        fm_error_set(err, FM_BADINPUT, "%s: the mesh encloses no volume",
                     path);
        return FM_BADINPUT;
    }
    *flipped = sign < 0;
    double c[3], C[6];
    for (int i = 0; i < 3; i++)
        c[i] = sign * a->m1[i] / 24 / V;
    for (int k = 0; k < 6; k++)
        C[k] = sign * a->m2[k] / 120;
    // second moments about the CoM, then the inertia tensor
    static const int ii[6] = {0, 1, 2, 0, 0, 1}, jj[6] = {0, 1, 2, 1, 2, 2};
    for (int k = 0; k < 6; k++)
        C[k] -= V * c[ii[k]] * c[jj[k]];
    memset(p, 0, sizeof *p);
    p->mass = rho * V;
    for (int i = 0; i < 3; i++)
        p->com[i] = a->r[i] + c[i];
    p->I[0] = rho * (C[1] + C[2]);
    p->I[1] = rho * (C[0] + C[2]);
    p->I[2] = rho * (C[0] + C[1]);
    for (int k = 3; k < 6; k++)
        p->I[k] = -rho * C[k];
    return FM_OK;
}

//---- the file formats ----

static uint32_t le32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
           (uint32_t)b[3] << 24;
}

static double lefloat(const unsigned char *b)
{
    uint32_t u = le32(b);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

// binary STL: an 80-byte header, a count, 50 bytes per triangle
static int read_stl_binary(macc *a, const unsigned char *buf, size_t n,
                           const char *path, fm_error *err)
{
    uint32_t nt = le32(buf + 80);
    for (uint32_t t = 0; t < nt; t++) {
        const unsigned char *f = buf + 84 + 50 * (size_t)t + 12;
        double v[3][3];
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) {
                v[k][i] = lefloat(f + 12 * k + 4 * i);
                if (!isfinite(v[k][i])) {
                    fm_error_set(err, FM_BADINPUT, "%s: triangle %u of the "
                                 "binary STL has a coordinate that is not "
                                 "a finite number", path, (unsigned)t + 1);
                    return FM_BADINPUT;
                }
            }
        macc_tri(a, v[0], v[1], v[2]);
    }
    (void)n;
    return FM_OK;
}

// the line at *rest, cut at its '\n'; *rest moves past it (NULL at the
// end of the text)
static char *next_line(char **rest)
{
    char *line = *rest;
    if (!line)
        return NULL;
    char *nl = strchr(line, '\n');
    if (nl)
        *nl++ = 0;
    *rest = nl;
    return line;
}

// the next whitespace-separated word of a line: start, length
static const char *word(const char **p, size_t *len)
{
    const char *s = *p;
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    const char *e = s;
    while (*e && *e != ' ' && *e != '\t' && *e != '\r' && *e != '\n')
        e++;
    *p = e;
    *len = (size_t)(e - s);
    return s;
}

static int word_is(const char *w, size_t len, const char *lit)
{
    return len == strlen(lit) && memcmp(w, lit, len) == 0;
}

// len numbers after *p on one line; else an error at the column
static int line_nums(const char **p, const char *line, double *out, int len,
                     const char *path, int ln, fm_error *err)
{
    for (int i = 0; i < len; i++) {
        size_t wl;
        const char *w = word(p, &wl);
        char buf[64], *end;
        if (wl == 0 || wl >= sizeof buf) {
            fm_error_at(err, path, ln, (int)(w - line) + 1, "expected %d "
                        "numbers", len);
            return FM_BADINPUT;
        }
        memcpy(buf, w, wl);
        buf[wl] = 0;
        out[i] = fm_strtod(buf, &end);
        if (*end || !isfinite(out[i])) {
            fm_error_at(err, path, ln, (int)(w - line) + 1, "'%s' is not a "
                        "finite number", buf);
            return FM_BADINPUT;
        }
    }
    return FM_OK;
}

// ASCII STL: facet normal .. / outer loop / vertex x y z (3) / endloop /
// endfacet, between solid and endsolid; the normals are not needed
static int read_stl_ascii(macc *a, char *buf, const char *path,
                          fm_error *err)
{
    static const char *const known[] = {"solid", "facet", "endfacet",
                                        "endsolid", "outer"};
    double v[3][3];
    int nv = -1, ln = 0; // nv: vertices of the open loop, -1 none open
    for (char *rest = buf, *line; (line = next_line(&rest)); ) {
        ln++;
        const char *p = line;
        size_t wl;
        const char *w = word(&p, &wl);
        int col = (int)(w - line) + 1;
        if (word_is(w, wl, "vertex")) {
            if (nv < 0 || nv == 3) {
                fm_error_at(err, path, ln, col, nv < 0 ? "a vertex outside "
                            "an 'outer loop'" : "a facet with more than 3 "
                            "vertices");
                return FM_BADINPUT;
            }
            if (line_nums(&p, line, v[nv], 3, path, ln, err))
                return FM_BADINPUT;
            nv++;
        } else if (word_is(w, wl, "outer")) {
            nv = 0;
        } else if (word_is(w, wl, "endloop")) {
            if (nv != 3) {
                fm_error_at(err, path, ln, col, "a facet with %d vertices "
                            "(a triangle has 3)", nv < 0 ? 0 : nv);
                return FM_BADINPUT;
            }
            macc_tri(a, v[0], v[1], v[2]);
            nv = -1;
        } else if (wl > 0) {
            size_t k = 0;
            while (k < sizeof known / sizeof known[0] &&
                   !word_is(w, wl, known[k]))
                k++;
            if (k == sizeof known / sizeof known[0]) {
                fm_error_at(err, path, ln, col, "unexpected '%.*s' in an "
                            "ASCII STL", (int)(wl > 40 ? 40 : wl), w);
                return FM_BADINPUT;
            }
        }
    }
    if (nv >= 0) {
        fm_error_at(err, path, ln, 1, "the file ends inside a facet");
        return FM_BADINPUT;
    }
    return FM_OK;
}

// Wavefront OBJ: v x y z and f i j k ... (i, i/t, i//n, i/t/n; negative
// indices count back); a polygon is a fan of triangles; the rest ignored
static int read_obj(macc *a, char *buf, const char *path, fm_error *err)
{
    double *v = NULL;
    size_t nv = 0, cap = 0;
    int ln = 0, rc = FM_OK;
    for (char *rest = buf, *line; rc == FM_OK &&
                                  (line = next_line(&rest)); ) {
        ln++;
        const char *p = line;
        size_t wl;
        const char *w = word(&p, &wl);
        if (word_is(w, wl, "v")) {
            if (nv == cap) {
                size_t nc = cap ? 2 * cap : 1024;
                double *nvp = realloc(v, 3 * nc * sizeof *v);
                if (!nvp) {
                    fm_error_set(err, FM_FAIL, "out of memory");
                    rc = FM_FAIL;
                    break;
                }
                v = nvp, cap = nc;
            }
            rc = line_nums(&p, line, v + 3 * nv, 3, path, ln, err);
            nv++;
        } else if (word_is(w, wl, "f")) {
            long idx[3];
            int k = 0;
            for (;;) {
                const char *s = word(&p, &wl);
                if (wl == 0)
                    break;
                char *end;
                long i = strtol(s, &end, 10);
                if (end == s || (end < s + wl && *end != '/') ||
                    i == 0 || (i > 0 ? (size_t)i > nv : (size_t)-i > nv)) {
                    fm_error_at(err, path, ln, (int)(s - line) + 1,
                                "'%.*s' is no vertex defined before it "
                                "(%zu so far)", (int)(wl > 40 ? 40 : wl), s,
                                nv);
                    rc = FM_BADINPUT;
                    break;
                }
                idx[k < 2 ? k : 2] = i > 0 ? i - 1 : (long)nv + i;
                if (++k >= 3) {
                    macc_tri(a, v + 3 * idx[0], v + 3 * idx[1],
                             v + 3 * idx[2]);
                    idx[1] = idx[2];
                }
            }
            if (rc == FM_OK && k < 3) {
                fm_error_at(err, path, ln, 1, "a face with %d vertices", k);
                rc = FM_BADINPUT;
            }
        }
    }
    free(v);
    return rc;
}

// the whole file, NUL-terminated
static unsigned char *slurp(const char *path, size_t *n, fm_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fm_error_set(err, FM_BADINPUT, "%s: cannot open: %s", path,
                     FM_STRERROR(errno));
        return NULL;
    }
    unsigned char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (cap - len < 65536) {
            size_t nc = cap ? 2 * cap : 65536 * 2;
            unsigned char *nb = realloc(buf, nc + 1);
            if (!nb) {
                free(buf);
                fclose(f);
                fm_error_set(err, FM_FAIL, "out of memory");
                return NULL;
            }
            buf = nb, cap = nc;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        fm_error_set(err, FM_BADINPUT, "%s: cannot read", path);
        return NULL;
    }
    buf[len] = 0;
    *n = len;
    return buf;
}

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), m = strlen(tail);
    if (n < m)
        return 0;
    for (size_t i = 0; i < m; i++)
        if ((s[n - m + i] | 0x20) != tail[i])
            return 0;
    return 1;
}

int fm_mp_mesh(const char *path, const double scale[3], double rho,
               fm_massprops *p, int *flipped, fm_error *err)
{
    size_t n = 0;
    unsigned char *buf = slurp(path, &n, err);
    if (!buf)
        return fm_error_code(err);
    macc a;
    memset(&a, 0, sizeof a);
    a.scale = scale;
    int rc;
    const char *t = (const char *)buf;
    while (*t == ' ' || *t == '\t' || *t == '\r' || *t == '\n')
        t++;
    if (ends_with(path, ".obj")) {
        rc = read_obj(&a, (char *)buf, path, err);
    } else if (n >= 84 && n == 84 + 50 * (size_t)le32(buf + 80)) {
        // the size decides: binary files may start with "solid" too
        rc = read_stl_binary(&a, buf, n, path, err);
    } else if (strncmp(t, "solid", 5) == 0 && strlen(t) == n - (size_t)(
                   t - (const char *)buf)) {
        rc = read_stl_ascii(&a, (char *)buf, path, err);
    } else if (ends_with(path, ".stl")) {
        if (n >= 84)
            fm_error_set(err, FM_BADINPUT, "%s: a binary STL of %zu bytes "
                         "must declare %zu triangles, not %u (truncated?)",
                         path, n, (n - 84) / 50, (unsigned)le32(buf + 80));
        else
            fm_error_set(err, FM_BADINPUT, "%s: %zu bytes: too short for "
                         "an STL", path, n);
        rc = FM_BADINPUT;
    } else {
        fm_error_set(err, FM_BADINPUT, "%s: not an STL or OBJ mesh (other "
                     "formats, COLLADA .dae among them, are not read)",
                     path);
        rc = FM_BADINPUT;
    }
    free(buf);
    if (rc == FM_OK)
        rc = macc_finish(&a, path, rho, p, flipped, err);
    return rc;
}
