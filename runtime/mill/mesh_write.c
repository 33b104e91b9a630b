/* mesh_write.c: a workpiece mesh (mesh.h) as binary STL and as VTK XML
 * PolyData.
 *
 * The .vtp follows VTK's "VTK File Formats" (XML, file version 0.1, which
 * VTK 9's own writer still writes: offsets are the end of each cell, no
 * leading 0, and UInt64 headers are allowed): one Piece
 * with Points (Float32 x 3), Polys (Int32 connectivity and offsets) and a
 * PointData array "deviation" (Float32), each inline in base64 "binary"
 * encoding: the array's length in bytes (UInt64, header_type) encoded on
 * its own, then the raw little-endian array encoded on its own (each with
 * its padding: VTK decodes the header first, then the data).
 */
#include "mill/mesh.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

//---- STL ----

/* x as 4 little-endian bytes */
static void put_f32(unsigned char *b, float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    for (int k = 0; k < 4; k++)
        b[k] = (unsigned char)(u >> (8 * k));
}

int fm_mesh_write_stl(const fm_mesh *mesh, FILE *f, const char *title,
                      fm_error *err)
{
    if (mesh->ntri > 0xffffffffL) {
        fm_error_set(err, FM_FAIL, "stl: %ld triangles exceed the format",
                     mesh->ntri);
        return FM_FAIL;
    }
    unsigned char head[84];
    memset(head, 0, sizeof head);
    snprintf((char *)head, 80, "%s", title ? title : "flexmill");
    for (int k = 0; k < 4; k++)
        head[80 + k] = (unsigned char)((uint32_t)mesh->ntri >> (8 * k));
    fwrite(head, 1, sizeof head, f);
    for (long t = 0; t < mesh->ntri; t++) {
        const float(*p)[3] = &mesh->pt[3 * t];
        double e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = (double)p[1][k] - p[0][k];
            e2[k] = (double)p[2][k] - p[0][k];
        }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        unsigned char buf[50];
        for (int k = 0; k < 3; k++) {
            put_f32(buf + 4 * k, len > 0 ? (float)(n[k] / len) : 0.0f);
            for (int c = 0; c < 3; c++)
                put_f32(buf + 12 + 12 * c + 4 * k, p[c][k]);
        }
        buf[48] = buf[49] = 0;
        fwrite(buf, 1, sizeof buf, f);
    }
    if (ferror(f)) {
        fm_error_set(err, FM_FAIL, "stl: write failed");
        return FM_FAIL;
    }
    return FM_OK;
}

//---- welding corners into points ----

/* hash of a position's bits */
static uint64_t pos_hash(const float *p)
{
    uint32_t u[3];
    memcpy(u, p, sizeof u);
    uint64_t h = 1469598103934665603ull;
    for (int k = 0; k < 3; k++) {
        h ^= u[k];
        h *= 1099511628211ull;
        h ^= h >> 29;
    }
    return h;
}

/* the point index of every corner (bit-identical positions are one
 * point) into id[3 ntri]; first[] receives, per point, its first corner.
 * Returns the point count, or -1 when out of memory. */
static long weld(const fm_mesh *mesh, long *id, long *first)
{
    size_t nc = 3 * (size_t)mesh->ntri, cap = 16;
    while (cap < 2 * nc)
        cap *= 2;
    long *tab = malloc(sizeof *tab * cap);
    if (!tab)
        return -1;
    for (size_t i = 0; i < cap; i++)
        tab[i] = -1;
    long np = 0;
    for (size_t c = 0; c < nc; c++) {
        const float *p = mesh->pt[c];
        size_t h = (size_t)pos_hash(p) & (cap - 1);
        while (tab[h] >= 0 && memcmp(mesh->pt[first[tab[h]]], p, 3 * sizeof(float)))
            h = (h + 1) & (cap - 1);
        if (tab[h] < 0) {
            tab[h] = np;
            first[np++] = (long)c;
        }
        id[c] = tab[h];
    }
    free(tab);
    return np;
}

//---- base64 ----

typedef struct b64 {
    FILE *f;
    unsigned char buf[3];
    int n;    /* bytes in buf */
} b64;

static const char b64_abc[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* the 4 characters of buf (n bytes, '=' for the missing ones) */
static void b64_flush(b64 *e)
{
    if (!e->n)
        return;
    unsigned char *b = e->buf;
    if (e->n < 3)
        memset(b + e->n, 0, (size_t)(3 - e->n));
    char out[4] = {b64_abc[b[0] >> 2], b64_abc[(b[0] & 3) << 4 | b[1] >> 4],
                   b64_abc[(b[1] & 15) << 2 | b[2] >> 6], b64_abc[b[2] & 63]};
    if (e->n < 3)
        out[3] = '=';
    if (e->n < 2)
        out[2] = '=';
    fwrite(out, 1, 4, e->f);
    e->n = 0;
}

static void b64_put(b64 *e, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        e->buf[e->n++] = p[i];
        if (e->n == 3)
            b64_flush(e);
    }
}

/* a DataArray's content: the byte count (UInt64), then the bytes, on one
 * line (VTK 9.1's reader fails on a line break inside the data) */
static void b64_array(FILE *f, const void *data, size_t bytes)
{
    b64 e = {f, {0, 0, 0}, 0};
    uint64_t len = bytes;
    b64_put(&e, &len, sizeof len); /* little-endian, checked by the caller */
    b64_flush(&e);
    b64_put(&e, data, bytes);
    b64_flush(&e);
    fputc('\n', f);
}

//---- VTK XML PolyData ----

int fm_mesh_write_vtp(const fm_mesh *mesh, FILE *f, long *npoints,
                      fm_error *err)
{
    const uint16_t one = 1;
    if (*(const unsigned char *)&one != 1) {
        fm_error_set(err, FM_FAIL, "vtp: written little-endian only");
        return FM_FAIL;
    }
    size_t nc = 3 * (size_t)mesh->ntri;
    long *id = malloc(sizeof *id * (nc ? nc : 1));
    long *first = malloc(sizeof *first * (nc ? nc : 1));
    long np = id && first ? weld(mesh, id, first) : -1;
    float *pts = np >= 0 ? malloc(sizeof(float) * 3 * (size_t)(np ? np : 1)) : NULL;
    float *dev = np >= 0 ? malloc(sizeof(float) * (size_t)(np ? np : 1)) : NULL;
    int32_t *conn = malloc(sizeof *conn * (nc ? nc : 1));
    int32_t *off = malloc(sizeof *off * (size_t)(mesh->ntri ? mesh->ntri : 1));
    if (nc > INT32_MAX) {
        np = -1;
        fm_error_set(err, FM_FAIL, "vtp: %ld triangles exceed 32-bit "
                     "indices", mesh->ntri);
    }
    if (np < 0 || !pts || !dev || !conn || !off) {
        free(id);
        free(first);
        free(pts);
        free(dev);
        free(conn);
        free(off);
        fm_error_set(err, FM_FAIL, "vtp: out of memory");
        return FM_FAIL;
    }
    for (long i = 0; i < np; i++) {
        memcpy(pts + 3 * i, mesh->pt[first[i]], 3 * sizeof(float));
        dev[i] = mesh->dev ? mesh->dev[first[i]] : 0.0f;
    }
    for (size_t c = 0; c < nc; c++)
        conn[c] = (int32_t)id[c];
    for (long t = 0; t < mesh->ntri; t++)
        off[t] = (int32_t)(3 * (t + 1));
    // the deviation's finite range, for readers that show it
    double lo = INFINITY, hi = -INFINITY;
    for (long i = 0; i < np; i++)
        if (isfinite(dev[i])) {
            lo = dev[i] < lo ? dev[i] : lo;
            hi = dev[i] > hi ? dev[i] : hi;
        }
    if (lo > hi)
        lo = hi = 0;

    fprintf(f, "<?xml version=\"1.0\"?>\n"
               "<!-- flexmill workpiece: surface in m, deviation from the "
               "ideal part in m\n"
               "     (> 0 material left, < 0 overcut, NaN unpaired) -->\n"
               "<VTKFile type=\"PolyData\" version=\"0.1\" "
               "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
               "  <PolyData>\n"
               "    <Piece NumberOfPoints=\"%ld\" NumberOfVerts=\"0\" "
               "NumberOfLines=\"0\" NumberOfStrips=\"0\" "
               "NumberOfPolys=\"%ld\">\n", np, mesh->ntri);
    fprintf(f, "      <PointData Scalars=\"deviation\">\n"
               "        <DataArray type=\"Float32\" Name=\"deviation\" "
               "format=\"binary\" RangeMin=\"%.9g\" RangeMax=\"%.9g\">\n",
            lo, hi);
    b64_array(f, dev, sizeof(float) * (size_t)np);
    fprintf(f, "        </DataArray>\n      </PointData>\n"
               "      <Points>\n        <DataArray type=\"Float32\" "
               "NumberOfComponents=\"3\" format=\"binary\">\n");
    b64_array(f, pts, sizeof(float) * 3 * (size_t)np);
    fprintf(f, "        </DataArray>\n      </Points>\n      <Polys>\n"
               "        <DataArray type=\"Int32\" Name=\"connectivity\" "
               "format=\"binary\">\n");
    b64_array(f, conn, sizeof *conn * nc);
    fprintf(f, "        </DataArray>\n        <DataArray type=\"Int32\" "
               "Name=\"offsets\" format=\"binary\">\n");
    b64_array(f, off, sizeof *off * (size_t)mesh->ntri);
    fprintf(f, "        </DataArray>\n      </Polys>\n    </Piece>\n"
               "  </PolyData>\n</VTKFile>\n");
    free(id);
    free(first);
    free(pts);
    free(dev);
    free(conn);
    free(off);
    if (npoints)
        *npoints = np;
    if (ferror(f)) {
        fm_error_set(err, FM_FAIL, "vtp: write failed");
        return FM_FAIL;
    }
    return FM_OK;
}
