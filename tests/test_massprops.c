/* test_massprops.c: mass, centre of mass and inertia of uniform solids
 * (generator/massprops.c), which import-urdf gives the links that have no
 * <inertial>: a wrong inertia there is silent, it only makes the model's
 * dynamics wrong.  So every value is checked against a closed form worked
 * out by hand, never against another run of the code: the primitives,
 * the placement (URDF's rpy order, I' = R I R^T), the parallel-axis sum,
 * and the solid a mesh bounds in each file format (binary and ASCII STL,
 * OBJ with quads, polygons and every index form), scaled, wound either
 * way, and every way a file is refused, with its message and place.  The
 * meshes are written at run time from vertex lists whose coordinates are
 * exact in float (multiples of 1/64), so the STL files hold them exactly
 * and the tolerances can be those of double rounding; only the rotated
 * box's vertices are rounded to float on purpose. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "generator/massprops.h"

static const double one[3] = {1, 1, 1};

//---- fixture: a temporary directory and the files written into it ----

#define NFILES 64

typedef struct fx {
    char dir[256];
    char path[NFILES][512];
    int n;
} fx;

static int setup(void **state)
{
    fx *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    snprintf(f->dir, sizeof f->dir, "%s", fm_test_tmpdir());
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fx *f = *state;
    for (int i = 0; i < f->n; i++)
        unlink(f->path[i]);
    rmdir(f->dir);
    free(f);
    return 0;
}

// a path in the directory, removed by teardown
static const char *fx_path(fx *f, const char *name)
{
    assert_true(f->n < NFILES);
    // through a local buffer: gcc cannot tell that name is not in *f
    char buf[sizeof f->path[0]];
    snprintf(buf, sizeof buf, "%s/%s", f->dir, name);
    char *p = f->path[f->n++];
    memcpy(p, buf, sizeof buf);
    return p;
}

static void write_file(const char *path, const void *buf, size_t n)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(buf, 1, n, fp), n);
    assert_int_equal(fclose(fp), 0);
}

static void write_text(const char *path, const char *text)
{
    write_file(path, text, strlen(text));
}

//---- meshes: shared vertices, faces wound counter-clockwise seen from
// outside (the polygons as OBJ has them; the STL writers make fans) ----

#define MAXV 128
#define MAXF 64
#define MAXFV 64

typedef struct mesh {
    int nv, nf;
    double v[MAXV][3];
    int fn[MAXF];             /* vertices of face k                       */
    int f[MAXF][MAXFV];       /* their indices, from 0                    */
} mesh;

static int add_v(mesh *m, double x, double y, double z)
{
    assert_true(m->nv < MAXV);
    m->v[m->nv][0] = x, m->v[m->nv][1] = y, m->v[m->nv][2] = z;
    return m->nv++;
}

static void add_f(mesh *m, int n, const int *idx)
{
    assert_true(m->nf < MAXF && n <= MAXFV);
    m->fn[m->nf] = n;
    memcpy(m->f[m->nf], idx, n * sizeof *idx);
    m->nf++;
}

// the box [lo, lo + s] as 6 quads; vertex k has coordinate i at the high
// end when bit i of k is set
static void mesh_box(mesh *m, const double lo[3], const double s[3])
{
    m->nv = m->nf = 0;
    for (int k = 0; k < 8; k++)
        add_v(m, lo[0] + (k & 1 ? s[0] : 0), lo[1] + (k & 2 ? s[1] : 0),
              lo[2] + (k & 4 ? s[2] : 0));
    // (0,0) (1,0) (1,1) (0,1) in the face's axes b, c circle +e_a, as
    // e_b x e_c = e_a: outward on the high side, reversed on the low
    static const int ub[4] = {0, 1, 1, 0}, uc[4] = {0, 0, 1, 1};
    for (int a = 0; a < 3; a++) {
        int b = (a + 1) % 3, c = (a + 2) % 3;
        for (int side = 0; side < 2; side++) {
            int q[4];
            for (int i = 0; i < 4; i++) {
                int j = side ? i : 3 - i;
                q[i] = side << a | ub[j] << b | uc[j] << c;
            }
            add_f(m, 4, q);
        }
    }
}

// the tetrahedron 0, a e_x, b e_y, c e_z, moved by t
static void mesh_tetra(mesh *m, double a, double b, double c,
                       const double t[3])
{
    m->nv = m->nf = 0;
    add_v(m, t[0], t[1], t[2]);
    add_v(m, t[0] + a, t[1], t[2]);
    add_v(m, t[0], t[1] + b, t[2]);
    add_v(m, t[0], t[1], t[2] + c);
    // faces z = 0, y = 0, x = 0 facing -z, -y, -x, then the slanted one
    static const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int k = 0; k < 4; k++)
        add_f(m, 3, f[k]);
}

// the tetrahedron p0 + A (0, e_1, e_2, e_3), A's columns the edges from
// p0, wound outward whichever sign det A has
static void mesh_tetra_affine(mesh *m, const double p0[3],
                              const double A[9])
{
    m->nv = m->nf = 0;
    add_v(m, p0[0], p0[1], p0[2]);
    for (int j = 0; j < 3; j++)
        add_v(m, p0[0] + A[j], p0[1] + A[3 + j], p0[2] + A[6 + j]);
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) -
                 A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    static const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int k = 0; k < 4; k++) {
        int g[3] = {f[k][0], f[k][1], f[k][2]};
        if (det < 0)
            g[1] = f[k][2], g[2] = f[k][1];
        add_f(m, 3, g);
    }
}

// the prism over the regular n-gon of circumradius r, z in [-len/2, len/2]
static void mesh_prism(mesh *m, int n, double r, double len)
{
    m->nv = m->nf = 0;
    for (int k = 0; k < 2 * n; k++) {
        double t = 2 * M_PI * (k % n) / n;
        add_v(m, r * cos(t), r * sin(t), k < n ? -len / 2 : len / 2);
    }
    int top[MAXFV], bottom[MAXFV];
    for (int k = 0; k < n; k++)
        top[k] = n + k, bottom[k] = n - 1 - k;
    add_f(m, n, top);
    add_f(m, n, bottom);
    for (int k = 0; k < n; k++) {
        int k1 = (k + 1) % n;
        int q[4] = {k, k1, n + k1, n + k};
        add_f(m, 4, q);
    }
}

// v -> R v + t, rounded to float as an STL would store it
static void mesh_move(mesh *m, const double R[9], const double t[3])
{
    for (int k = 0; k < m->nv; k++) {
        double *v = m->v[k], w[3];
        for (int i = 0; i < 3; i++)
            w[i] = t[i] + R[3 * i] * v[0] + R[3 * i + 1] * v[1] +
                   R[3 * i + 2] * v[2];
        for (int i = 0; i < 3; i++)
            v[i] = (float)w[i];
    }
}

// every face wound the other way
static void mesh_flip(mesh *m)
{
    for (int k = 0; k < m->nf; k++)
        for (int i = 0, j = m->fn[k] - 1; i < j; i++, j--) {
            int t = m->f[k][i];
            m->f[k][i] = m->f[k][j];
            m->f[k][j] = t;
        }
}

static int mesh_ntri(const mesh *m)
{
    int n = 0;
    for (int k = 0; k < m->nf; k++)
        n += m->fn[k] - 2;
    return n;
}

// vertex i (0, 1, 2) of fan triangle j (from 1) of face k
static const double *fan(const mesh *m, int k, int j, int i)
{
    return m->v[m->f[k][i == 0 ? 0 : j + i - 1]];
}

static void put_le32(unsigned char *b, uint32_t u)
{
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)(u >> 8 * i);
}

static void put_float(unsigned char *b, double x)
{
    float f = (float)x;
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    put_le32(b, u);
}

// the bytes of m as a binary STL whose header starts with head; the
// normals stay zero, as readers must not rely on them; caller frees
static unsigned char *stl_binary(const mesh *m, const char *head, size_t *n)
{
    int nt = mesh_ntri(m);
    *n = 84 + 50 * (size_t)nt;
    unsigned char *b = calloc(1, *n), *t = b + 84;
    assert_non_null(b);
    memcpy(b, head, strlen(head) < 80 ? strlen(head) : 80);
    put_le32(b + 80, (uint32_t)nt);
    for (int k = 0; k < m->nf; k++)
        for (int j = 1; j + 1 < m->fn[k]; j++, t += 50)
            for (int i = 0; i < 3; i++)
                for (int c = 0; c < 3; c++)
                    put_float(t + 12 + 12 * i + 4 * c, fan(m, k, j, i)[c]);
    return b;
}

static void write_stl_binary(const char *path, const mesh *m)
{
    size_t n;
    unsigned char *b = stl_binary(m, "flexmill test_massprops", &n);
    write_file(path, b, n);
    free(b);
}

static void write_stl_ascii(const char *path, const mesh *m, const char *eol)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    fprintf(fp, "solid x%s", eol);
    for (int k = 0; k < m->nf; k++)
        for (int j = 1; j + 1 < m->fn[k]; j++) {
            fprintf(fp, "  facet normal 0 0 0%s    outer loop%s", eol, eol);
            for (int i = 0; i < 3; i++) {
                const double *v = fan(m, k, j, i);
                fprintf(fp, "      vertex %.9g %.9g %.9g%s", v[0], v[1],
                        v[2], eol);
            }
            fprintf(fp, "    endloop%s  endfacet%s", eol, eol);
        }
    fprintf(fp, "endsolid x%s", eol);
    assert_int_equal(fclose(fp), 0);
}

// each face in one of the index forms by turns: i, i/t/n, i//n, i/t and
// the negative i counting back from the last vertex; %.17g keeps doubles
static void write_obj(const char *path, const mesh *m)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    fprintf(fp, "# test_massprops\no solid\n");
    for (int k = 0; k < m->nv; k++)
        fprintf(fp, "v %.17g %.17g %.17g\n", m->v[k][0], m->v[k][1],
                m->v[k][2]);
    fprintf(fp, "vt 0 0\nvn 0 0 1\ns off\n");
    for (int k = 0; k < m->nf; k++) {
        fputc('f', fp);
        for (int j = 0; j < m->fn[k]; j++) {
            int i = m->f[k][j] + 1;
            switch (k % 5) {
            case 0: fprintf(fp, " %d", i); break;
            case 1: fprintf(fp, " %d/1/1", i); break;
            case 2: fprintf(fp, " %d//1", i); break;
            case 3: fprintf(fp, " %d/1", i); break;
            default: fprintf(fp, " %d", i - 1 - m->nv); break;
            }
        }
        fputc('\n', fp);
    }
    assert_int_equal(fclose(fp), 0);
}

enum { BIN, ASC, OBJ, NFMT };
static const char *const fmt_name[NFMT] = {"binary STL", "ASCII STL",
                                           "OBJ"};

static const char *write_mesh(fx *f, const char *stem, const mesh *m,
                              int fmt)
{
    // .STL in capitals as SolidWorks' URDF exporter writes it
    static const char *const ext[NFMT] = {"_b.STL", "_a.stl", ".obj"};
    char name[128];
    snprintf(name, sizeof name, "%s%s", stem, ext[fmt]);
    const char *path = fx_path(f, name);
    if (fmt == BIN)
        write_stl_binary(path, m);
    else if (fmt == ASC)
        write_stl_ascii(path, m, "\n");
    else
        write_obj(path, m);
    return path;
}

static void read_mesh(const char *path, const double scale[3], double rho,
                      fm_massprops *p, int *flipped)
{
    fm_error err = {0};
    *flipped = -1;
    int rc = fm_mp_mesh(path, scale, rho, p, flipped, &err);
    if (rc != FM_OK)
        fail_msg("%s: rc %d: %s", path, rc, err.msg);
}

//---- comparisons ----

// mass and inertia to rel of their size, the com to rel of the solid's
// (its radius of gyration); the entry by name, as one helper checks all
static void expect_mp(const char *what, const fm_massprops *got,
                      const fm_massprops *want, double rel)
{
    static const char *const name[10] = {"mass", "com x", "com y", "com z",
                                         "Ixx", "Iyy", "Izz", "Ixy", "Ixz",
                                         "Iyz"};
    double tr = want->I[0] + want->I[1] + want->I[2];
    double len = sqrt(tr / want->mass);
    double g[10], w[10], fl[10];
    g[0] = got->mass, w[0] = want->mass, fl[0] = want->mass;
    for (int i = 0; i < 3; i++)
        g[1 + i] = got->com[i], w[1 + i] = want->com[i], fl[1 + i] = len;
    for (int i = 0; i < 6; i++)
        g[4 + i] = got->I[i], w[4 + i] = want->I[i], fl[4 + i] = tr;
    for (int k = 0; k < 10; k++) {
        double scale = fmax(fmax(fabs(g[k]), fabs(w[k])), fl[k]);
        if (!(fabs(g[k] - w[k]) <= rel * scale))
            fail_msg("%s: %s = %.17g, expected %.17g (differ by %.3g, "
                     "allowed %.3g)", what, name[k], g[k], w[k],
                     fabs(g[k] - w[k]), rel * scale);
    }
}

static fm_massprops mp(double m, double cx, double cy, double cz,
                       double xx, double yy, double zz, double xy,
                       double xz, double yz)
{
    return (fm_massprops){m, {cx, cy, cz}, {xx, yy, zz, xy, xz, yz}};
}

// the box primitive with its com moved to c
static fm_massprops box_at(double rho, const double s[3], const double c[3])
{
    fm_massprops p;
    fm_mp_box(rho, s, &p);
    memcpy(p.com, c, sizeof p.com);
    return p;
}

//---- 3x3 matrices, row-major ----

static void tensor(const double I[6], double M[9])
{
    double t[9] = {I[0], I[3], I[4], I[3], I[1], I[5], I[4], I[5], I[2]};
    memcpy(M, t, sizeof t);
}

static void mat_mul(const double A[9], const double B[9], double C[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] +
                           A[3 * i + 2] * B[6 + j];
    memcpy(C, t, sizeof t);
}

static void mat_transpose(const double A[9], double T[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * j + i] = A[3 * i + j];
}

static double det3(const double A[9])
{
    return A[0] * (A[4] * A[8] - A[5] * A[7]) -
           A[1] * (A[3] * A[8] - A[5] * A[6]) +
           A[2] * (A[3] * A[7] - A[4] * A[6]);
}

// the sum of the principal 2x2 minors: with the trace and the
// determinant it fixes the characteristic polynomial, so the eigenvalues
static double minors2(const double A[9])
{
    return A[0] * A[4] - A[1] * A[3] + A[0] * A[8] - A[2] * A[6] +
           A[4] * A[8] - A[5] * A[7];
}

// the rotation by angle about axis a (right-handed)
static void rot_axis(int a, double angle, double R[9])
{
    int b = (a + 1) % 3, c = (a + 2) % 3;
    memset(R, 0, 9 * sizeof *R);
    R[4 * a] = 1;
    R[4 * b] = R[4 * c] = cos(angle);
    R[3 * c + b] = sin(angle);
    R[3 * b + c] = -sin(angle);
}

// URDF: R = Rz(yaw) Ry(pitch) Rx(roll), by products rather than by the
// expanded formula the code uses
static void rpy_matrix(const double rpy[3], double R[9])
{
    double X[9], Y[9], Z[9];
    rot_axis(0, rpy[0], X);
    rot_axis(1, rpy[1], Y);
    rot_axis(2, rpy[2], Z);
    mat_mul(Y, X, R);
    mat_mul(Z, R, R);
}

// Sylvester: the leading minors of the symmetric A all positive
static int pos_def(const double A[9])
{
    return A[0] > 0 && A[0] * A[4] - A[1] * A[3] > 0 && det3(A) > 0;
}

// the physical conditions on an inertia tensor of a solid: positive
// definite, and its principal moments obey the triangle inequality,
// which is S = tr(I)/2 E - I = integral of r r^T dm positive definite
// (S's eigenvalues are (I_j + I_k - I_i) / 2)
static void expect_physical(const char *what, const fm_massprops *p)
{
    double M[9], S[9];
    tensor(p->I, M);
    double h = (M[0] + M[4] + M[8]) / 2;
    for (int i = 0; i < 9; i++)
        S[i] = (i % 4 == 0 ? h : 0) - M[i];
    if (!(p->mass > 0) || !pos_def(M) || !pos_def(S))
        fail_msg("%s: not a solid's inertia: m %g, I %g %g %g %g %g %g",
                 what, p->mass, p->I[0], p->I[1], p->I[2], p->I[3],
                 p->I[4], p->I[5]);
    for (int i = 0; i < 3; i++)
        if (!(M[4 * i] < M[4 * ((i + 1) % 3)] + M[4 * ((i + 2) % 3)]))
            fail_msg("%s: I%d%d breaks the triangle inequality", what, i,
                     i);
}

//---- primitives ----

static void test_primitives(void **state)
{
    (void)state;
    fm_massprops p, want;
    // box 0.5 x 0.25 x 0.125 of steel: m = 7850/64; Ixx = m (1/16 +
    // 1/64) / 12 = 5 m / 768, Iyy = m (1/4 + 1/64) / 12 = 17 m / 768, Izz
    // = m (1/4 + 1/16) / 12 = 20 m / 768
    double s[3] = {0.5, 0.25, 0.125}, m = 7850.0 / 64;
    fm_mp_box(7850, s, &p);
    want = mp(m, 0, 0, 0, 5 * m / 768, 17 * m / 768, 20 * m / 768, 0, 0,
              0);
    expect_mp("box", &p, &want, 1e-15);

    // cylinder r 0.25, length 1, of aluminium: m = 2700 pi / 16; Ixx =
    // m (3/16 + 1) / 12 = 19 m / 192; Izz = m r^2 / 2 = m / 32
    m = 2700 * M_PI / 16;
    fm_mp_cylinder(2700, 0.25, 1, &p);
    want = mp(m, 0, 0, 0, 19 * m / 192, 19 * m / 192, m / 32, 0, 0, 0);
    expect_mp("cylinder", &p, &want, 1e-15);

    // sphere r 0.5 of water: m = 4/3 pi / 8 1000 = 500 pi / 3; I = 2/5 m
    // / 4 = m / 10
    m = 500 * M_PI / 3;
    fm_mp_sphere(1000, 0.5, &p);
    want = mp(m, 0, 0, 0, m / 10, m / 10, m / 10, 0, 0, 0);
    expect_mp("sphere", &p, &want, 1e-15);

    // linear in the density: a zero density gives a massless, not a
    // NaN, solid (URDF links may be massless)
    fm_mp_box(0, s, &p);
    assert_true(p.mass == 0 && p.I[0] == 0 && p.I[2] == 0);
}

//---- placement ----

static void test_place_translation(void **state)
{
    (void)state;
    double s[3] = {0.5, 0.25, 0.125}, c[3] = {0.25, 0.5, -1};
    fm_massprops p = box_at(1000, s, c), q = p;
    double xyz[3] = {1, -2, 0.5}, rpy0[3] = {0, 0, 0};
    fm_mp_place(&q, xyz, rpy0);
    fm_massprops want = p;
    for (int i = 0; i < 3; i++)
        want.com[i] = c[i] + xyz[i];
    expect_mp("translated", &q, &want, 0);
}

// quarter turns permute the box's axes: exact but for cos(pi/2) = 6e-17
static void test_place_quarter_turns(void **state)
{
    (void)state;
    double s[3] = {0.5, 0.25, 0.125}, c[3] = {1, 2, 3}, z[3] = {0, 0, 0};
    const double h = M_PI / 2;
    struct {
        const char *what;
        double rpy[3];
        int axis[3];         /* the body axis along parent x, y, z      */
        double com[3];       /* R c                                     */
    } cases[] = {
        // Rz: (x, y) -> (-y, x), so the parent's x extent is s_y
        {"yaw", {0, 0, h}, {1, 0, 2}, {-2, 1, 3}},
        {"roll", {h, 0, 0}, {0, 2, 1}, {1, -3, 2}},
        {"pitch", {0, h, 0}, {2, 1, 0}, {3, 2, -1}},
        // Ry(pi/2) Rx(pi/2): body x -> -e_z, y -> e_x, z -> -e_y; in the
        // other order body x would go to e_y
        {"roll and pitch", {h, h, 0}, {1, 2, 0}, {2, -3, -1}},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        fm_massprops p = box_at(1000, s, c);
        fm_mp_place(&p, z, cases[k].rpy);
        double t[3];
        for (int i = 0; i < 3; i++)
            t[i] = s[cases[k].axis[i]];
        fm_massprops want = box_at(1000, t, cases[k].com);
        expect_mp(cases[k].what, &p, &want, 1e-15);
    }
}

// a general rotation of a tensor with products: the invariants stay, and
// the entries are R I R^T with R built as the product Rz Ry Rx
static void test_place_general(void **state)
{
    (void)state;
    fm_massprops p = mp(2.5, 0.25, -0.5, 0.75, 0.3, 0.5, 0.6, 0.05, -0.1,
                        0.02);
    double xyz[3] = {0.125, 1, -0.25}, rpy[3] = {0.3, -0.7, 1.1};
    fm_massprops q = p;
    fm_mp_place(&q, xyz, rpy);

    double A[9], B[9];
    tensor(p.I, A);
    tensor(q.I, B);
    assert_close(B[0] + B[4] + B[8], A[0] + A[4] + A[8], 1e-14, 0);
    assert_close(minors2(B), minors2(A), 1e-14, 0);
    assert_close(det3(B), det3(A), 1e-14, 0);

    double R[9], Rt[9], W[9];
    rpy_matrix(rpy, R);
    mat_transpose(R, Rt);
    mat_mul(R, A, W);
    mat_mul(W, Rt, W);
    fm_massprops want = mp(p.mass, 0, 0, 0, W[0], W[4], W[8], W[1], W[2],
                           W[5]);
    for (int i = 0; i < 3; i++)
        want.com[i] = xyz[i] + R[3 * i] * p.com[0] +
                      R[3 * i + 1] * p.com[1] + R[3 * i + 2] * p.com[2];
    expect_mp("rpy (0.3, -0.7, 1.1)", &q, &want, 1e-14);
    // the products really are mixed in, or the check above proves little
    assert_true(fabs(q.I[3]) > 0.01 && fabs(q.I[4]) > 0.01 &&
                fabs(q.I[5]) > 0.01);
}

//---- composition ----

static void test_add_boxes(void **state)
{
    (void)state;
    // two 0.5 x 0.25 x 0.125 boxes end to end along x are one of length 1
    double s[3] = {0.5, 0.25, 0.125}, s2[3] = {1, 0.25, 0.125};
    double off[3] = {1, -0.5, 0.25};
    double c1[3] = {off[0] - 0.25, off[1], off[2]};
    double c2[3] = {off[0] + 0.25, off[1], off[2]};
    fm_massprops acc = {0}, a = box_at(2000, s, c1),
                 b = box_at(2000, s, c2);
    fm_mp_add(&acc, &a);
    fm_mp_add(&acc, &b);
    fm_massprops want = box_at(2000, s2, off);
    expect_mp("two boxes", &acc, &want, 1e-14);

    // two cubes of side 1/4 (m = 8000/64 = 125, own I = m/96) at off +-
    // (d, d, 0), d = 1/2: Ixx = Iyy = 2 (m/96 + m d^2), Izz = 2 (m/96 +
    // 2 m d^2), Ixy = -sum m x y = -2 m d^2 = -m/2
    double cube[3] = {0.25, 0.25, 0.25};
    double p1[3] = {off[0] + 0.5, off[1] + 0.5, off[2]};
    double p2[3] = {off[0] - 0.5, off[1] - 0.5, off[2]};
    fm_massprops acc2 = {0}, u = box_at(8000, cube, p1),
                 v = box_at(8000, cube, p2);
    fm_mp_add(&acc2, &u);
    fm_mp_add(&acc2, &v);
    double m = 125, ic = m / 96;
    want = mp(2 * m, off[0], off[1], off[2], 2 * (ic + m / 4),
              2 * (ic + m / 4), 2 * (ic + m / 2), -m / 2, 0, 0);
    expect_mp("two cubes on a diagonal", &acc2, &want, 1e-14);
}

static void test_add_zero(void **state)
{
    (void)state;
    fm_massprops p = mp(2.5, 0.25, -0.5, 0.75, 0.3, 0.5, 0.6, 0.05, -0.1,
                        0.02);
    fm_massprops acc = {0}, zero = {0};
    fm_mp_add(&acc, &p);
    expect_mp("zero + p", &acc, &p, 1e-15);
    fm_mp_add(&acc, &zero);
    expect_mp("p + zero", &acc, &p, 1e-15);
    // nothing and nothing stays nothing rather than 0/0
    fm_massprops none = {0};
    fm_mp_add(&none, &zero);
    assert_true(none.mass == 0 && none.com[0] == 0 && none.I[0] == 0);
}

//---- meshes ----

static const double box_lo[3] = {0.5, -0.25, 1};
static const double box_s[3] = {0.5, 0.25, 0.125};

static void test_mesh_box(void **state)
{
    fx *f = *state;
    mesh m;
    mesh_box(&m, box_lo, box_s);
    const double sc[3] = {2, 1, 0.5};
    double c[3], s2[3], c2[3];
    for (int i = 0; i < 3; i++) {
        c[i] = box_lo[i] + box_s[i] / 2;
        // scaling the file scales the box, its corner included
        s2[i] = box_s[i] * sc[i];
        c2[i] = (box_lo[i] + box_s[i] / 2) * sc[i];
    }
    fm_massprops want = box_at(1000, box_s, c);
    fm_massprops want2 = box_at(1000, s2, c2);
    for (int fmt = 0; fmt < NFMT; fmt++) {
        const char *path = write_mesh(f, "box", &m, fmt);
        fm_massprops p;
        int flipped;
        read_mesh(path, one, 1000, &p, &flipped);
        expect_mp(fmt_name[fmt], &p, &want, 1e-12);
        assert_int_equal(flipped, 0);
        read_mesh(path, sc, 1000, &p, &flipped);
        expect_mp(fmt_name[fmt], &p, &want2, 1e-12);
        assert_int_equal(flipped, 0);
    }

    // a binary file whose header starts with "solid", as some exporters
    // write: the size says binary
    size_t n;
    unsigned char *b = stl_binary(&m, "solid exported binary", &n);
    const char *path = fx_path(f, "solid_header.stl");
    write_file(path, b, n);
    free(b);
    fm_massprops p;
    int flipped;
    read_mesh(path, one, 1000, &p, &flipped);
    expect_mp("binary STL with a 'solid' header", &p, &want, 1e-12);

    // the extension is matched in any case
    path = fx_path(f, "BOX.OBJ");
    write_obj(path, &m);
    read_mesh(path, one, 1000, &p, &flipped);
    expect_mp("BOX.OBJ", &p, &want, 1e-12);
}

// the tetrahedron 0, a e_x, b e_y, c e_z: V = abc/6, com = (a, b, c)/4.
// By x = a u, y = b v, z = c w and the simplex integral of u^i v^j w^k,
// i! j! k! / (i + j + k + 3)!: the integral of x^2 dV is a^3 bc 2/120 and
// of x y dV is a^2 b^2 c / 120, so per unit mass x^2 -> a^2/10 and x y ->
// ab/20; about the com a^2/10 - a^2/16 = 3a^2/80 and ab/20 - ab/16 =
// -ab/80: Ixx = 3m (b^2 + c^2)/80, Ixy = -(-ab/80) m = m ab/80 (about the
// origin it would be -m ab/20 = -rho a^2 b^2 c/120)
static fm_massprops tetra_mp(double rho, double a, double b, double c,
                             const double t[3])
{
    double m = rho * a * b * c / 6;
    return mp(m, t[0] + a / 4, t[1] + b / 4, t[2] + c / 4,
              3 * m * (b * b + c * c) / 80, 3 * m * (a * a + c * c) / 80,
              3 * m * (a * a + b * b) / 80, m * a * b / 80, m * a * c / 80,
              m * b * c / 80);
}

static void test_mesh_tetra(void **state)
{
    fx *f = *state;
    const double a = 0.5, b = 0.75, c = 1.25, rho = 1000;
    const double t0[3] = {0, 0, 0}, t1[3] = {-0.5, 0.25, 2};
    const double sc[3] = {2, 1, 0.5};
    // the scaled tetrahedron (2a, b, c/2), moved by the scaled t1
    const double t1s[3] = {-1, 0.25, 1};
    fm_massprops want0 = tetra_mp(rho, a, b, c, t0);
    fm_massprops want1 = tetra_mp(rho, a, b, c, t1);
    fm_massprops want1s = tetra_mp(rho, 2 * a, b, c / 2, t1s);
    mesh m0, m1;
    mesh_tetra(&m0, a, b, c, t0);
    mesh_tetra(&m1, a, b, c, t1);
    for (int fmt = 0; fmt < NFMT; fmt++) {
        fm_massprops p;
        int flipped;
        read_mesh(write_mesh(f, "tetra0", &m0, fmt), one, rho, &p,
                  &flipped);
        expect_mp(fmt_name[fmt], &p, &want0, 1e-12);
        assert_int_equal(flipped, 0);
        const char *path = write_mesh(f, "tetra1", &m1, fmt);
        read_mesh(path, one, rho, &p, &flipped);
        expect_mp(fmt_name[fmt], &p, &want1, 1e-12);
        read_mesh(path, sc, rho, &p, &flipped);
        expect_mp(fmt_name[fmt], &p, &want1s, 1e-12);
    }
    // Windows line ends in an ASCII STL
    const char *path = fx_path(f, "tetra_crlf.stl");
    write_stl_ascii(path, &m1, "\r\n");
    fm_massprops p;
    int flipped;
    read_mesh(path, one, rho, &p, &flipped);
    expect_mp("ASCII STL, CRLF", &p, &want1, 1e-12);
}

// general tetrahedra p0 + A simplex, against the affine image of the unit
// simplex (V 1/6, covariance per unit volume about its com (4E - J)/80 by
// the integrals above): C = A cov A^T per unit mass, I = m (tr C E - C)
static void test_mesh_tetra_affine(void **state)
{
    fx *f = *state;
    uint64_t rng = 12345;
    for (int it = 0; it < 20; it++) {
        double p0[3], A[9];
        do {
            // multiples of 1/64: exact in float and in every product
            for (int i = 0; i < 3; i++)
                p0[i] = floor(fm_test_rand(&rng, -64, 64)) / 64;
            for (int i = 0; i < 9; i++)
                A[i] = floor(fm_test_rand(&rng, -64, 64)) / 64;
        } while (fabs(det3(A)) < 0.05);
        mesh m;
        mesh_tetra_affine(&m, p0, A);
        const char *p = write_mesh(f, "affine", &m, it % NFMT);
        double cov[9], At[9], C[9], rho = 500;
        for (int i = 0; i < 9; i++)
            cov[i] = (i % 4 == 0 ? 3.0 : -1.0) / 80;
        mat_transpose(A, At);
        mat_mul(A, cov, C);
        mat_mul(C, At, C);
        double mass = rho * fabs(det3(A)) / 6, tr = C[0] + C[4] + C[8];
        fm_massprops want = mp(mass, 0, 0, 0, mass * (tr - C[0]),
                               mass * (tr - C[4]), mass * (tr - C[8]),
                               -mass * C[1], -mass * C[2], -mass * C[5]);
        for (int i = 0; i < 3; i++)
            want.com[i] = p0[i] + (A[3 * i] + A[3 * i + 1] +
                                   A[3 * i + 2]) / 4;
        fm_massprops got;
        int flipped;
        read_mesh(p, one, rho, &got, &flipped);
        char what[64];
        snprintf(what, sizeof what, "tetrahedron %d (%s)", it,
                 fmt_name[it % NFMT]);
        expect_mp(what, &got, &want, 1e-12);
        assert_int_equal(flipped, 0);
        expect_physical(what, &got);
    }
}

// vertices rounded to float after the rotation: compared with the placed
// box primitive to what that rounding allows (2^-24 of coordinates of
// size 1 on edges of 1/4 and more)
static void test_mesh_rotated(void **state)
{
    fx *f = *state;
    double s[3] = {1, 0.5, 0.25}, lo[3] = {-0.5, -0.25, -0.125};
    double rpy[3] = {0.3, -0.7, 1.1}, xyz[3] = {0.25, -0.5, 0.75}, R[9];
    rpy_matrix(rpy, R);
    mesh m;
    mesh_box(&m, lo, s);
    mesh_move(&m, R, xyz);
    fm_massprops want;
    fm_mp_box(1000, s, &want);
    fm_mp_place(&want, xyz, rpy);
    double tr = want.I[0] + want.I[1] + want.I[2];
    assert_true(fabs(want.I[3]) > 0.01 * tr && fabs(want.I[4]) > 0.01 * tr
                && fabs(want.I[5]) > 0.01 * tr);
    for (int fmt = 0; fmt < NFMT; fmt++) {
        fm_massprops p;
        int flipped;
        read_mesh(write_mesh(f, "rotated", &m, fmt), one, 1000, &p,
                  &flipped);
        expect_mp(fmt_name[fmt], &p, &want, 1e-6);
        expect_physical(fmt_name[fmt], &p);
    }
}

// the prism over a regular n-gon, its caps single n-gon faces (OBJ fans
// them) and its coordinates doubles (OBJ text keeps 17 digits): split
// into n triangles of apex angle 2 pi/n at the centre, the cap has area A
// = n/2 r^2 sin(2 pi/n) and polar moment A r^2 (2 + cos(2 pi/n)) / 6 (a
// triangle 0, p, q has (|p|^2 + |q|^2 + p.q) / 6 of its area), half of it
// about x and y each
static void test_mesh_prism(void **state)
{
    fx *f = *state;
    const int n = 48;
    const double r = 0.5, len = 0.75, rho = 1000;
    mesh m;
    mesh_prism(&m, n, r, len);
    const char *path = fx_path(f, "prism.obj");
    write_obj(path, &m);
    fm_massprops p;
    int flipped;
    read_mesh(path, one, rho, &p, &flipped);
    double th = 2 * M_PI / n, A = n * r * r * sin(th) / 2;
    double mass = rho * A * len, j = mass * r * r * (2 + cos(th)) / 6;
    fm_massprops want = mp(mass, 0, 0, 0, j / 2 + mass * len * len / 12,
                           j / 2 + mass * len * len / 12, j, 0, 0, 0);
    expect_mp("48-gon prism", &p, &want, 1e-12);
    assert_int_equal(flipped, 0);
    // and it tends to the cylinder, to O(th^2)
    fm_massprops cyl;
    fm_mp_cylinder(rho, r, len, &cyl);
    expect_mp("48-gon prism against the cylinder", &p, &cyl, th * th);
}

// inward-facing triangles bound the same solid, and say so
static void test_mesh_flipped(void **state)
{
    fx *f = *state;
    mesh box, tet;
    mesh_box(&box, box_lo, box_s);
    const double t1[3] = {-0.5, 0.25, 2};
    mesh_tetra(&tet, 0.5, 0.75, 1.25, t1);
    double c[3];
    for (int i = 0; i < 3; i++)
        c[i] = box_lo[i] + box_s[i] / 2;
    fm_massprops wbox = box_at(1000, box_s, c);
    fm_massprops wtet = tetra_mp(1000, 0.5, 0.75, 1.25, t1);
    mesh_flip(&box);
    mesh_flip(&tet);
    for (int fmt = 0; fmt < NFMT; fmt++) {
        fm_massprops p;
        int flipped;
        read_mesh(write_mesh(f, "box_in", &box, fmt), one, 1000, &p,
                  &flipped);
        expect_mp(fmt_name[fmt], &p, &wbox, 1e-12);
        assert_int_equal(flipped, 1);
        read_mesh(write_mesh(f, "tetra_in", &tet, fmt), one, 1000, &p,
                  &flipped);
        expect_mp(fmt_name[fmt], &p, &wtet, 1e-12);
        assert_int_equal(flipped, 1);
    }
}

static void test_mesh_physical(void **state)
{
    fx *f = *state;
    // a long thin one too: the conditions must hold with margin there
    const double dims[][3] = {{0.5, 0.75, 1.25}, {0.125, 2, 0.25}};
    const double t[3] = {0.25, -1, 0.5};
    for (int k = 0; k < 2; k++) {
        mesh m;
        mesh_tetra(&m, dims[k][0], dims[k][1], dims[k][2], t);
        fm_massprops p;
        int flipped;
        read_mesh(write_mesh(f, k ? "thin" : "tetra", &m, BIN), one, 1000,
                  &p, &flipped);
        expect_physical(k ? "thin tetrahedron" : "tetrahedron", &p);
        // nonzero products, so the diagonal alone would not be the test
        assert_true(p.I[3] > 0 && p.I[4] > 0 && p.I[5] > 0);
    }
}

//---- refusals ----

// fm_mp_mesh on path fails with FM_BADINPUT, its message naming the file
// first and holding want
static void expect_refused(const char *path, const char *want)
{
    fm_error err = {0};
    fm_massprops p;
    int flipped = 0;
    int rc = fm_mp_mesh(path, one, 1000, &p, &flipped, &err);
    if (rc != FM_BADINPUT || err.code != FM_BADINPUT ||
        !strstr(err.msg, want))
        fail_msg("%s: rc %d, \"%s\"; expected FM_BADINPUT and \"%s\"",
                 path, rc, err.msg, want);
    if (strncmp(err.msg, path, strlen(path)) != 0)
        fail_msg("\"%s\" does not start with the file name", err.msg);
}

// the same for a message that starts "path:line:col: what"
static void expect_refused_at(const char *path, int line, int col,
                              const char *what)
{
    char want[1024];
    snprintf(want, sizeof want, "%s:%d:%d: %s", path, line, col, what);
    fm_error err = {0};
    fm_massprops p;
    int flipped = 0;
    int rc = fm_mp_mesh(path, one, 1000, &p, &flipped, &err);
    if (rc != FM_BADINPUT || strncmp(err.msg, want, strlen(want)) != 0)
        fail_msg("%s: rc %d, \"%s\"; expected FM_BADINPUT and \"%s...\"",
                 path, rc, err.msg, want);
}

static void test_mesh_not_closed(void **state)
{
    fx *f = *state;
    mesh m;
    mesh_box(&m, box_lo, box_s);
    // one triangle of the first quad's fan left out
    m.fn[0] = 3;
    for (int fmt = 0; fmt < NFMT; fmt++)
        expect_refused(write_mesh(f, "open", &m, fmt), "the mesh is not "
                       "closed");
    // one face turned inward: its area vector counts twice, not zero
    mesh_box(&m, box_lo, box_s);
    int t = m.f[2][1];
    m.f[2][1] = m.f[2][3];
    m.f[2][3] = t;
    expect_refused(write_mesh(f, "one_inward", &m, BIN), "not closed");
    // a tube: the box without its z faces; the area vectors still sum to
    // zero, the first moment of area is no multiple of the identity
    mesh_box(&m, box_lo, box_s);
    m.nf = 4;
    for (int fmt = 0; fmt < NFMT; fmt++)
        expect_refused(write_mesh(f, "tube", &m, fmt), "the mesh is not "
                       "closed (its 8 triangles' first moment of area is "
                       "no multiple of the identity");
}

static void test_mesh_no_volume(void **state)
{
    fx *f = *state;
    // a triangle and its back: closed, but flat
    mesh m = {0};
    add_v(&m, 0, 0, 0);
    add_v(&m, 1, 0, 0);
    add_v(&m, 0, 1, 0);
    int t[2][3] = {{0, 1, 2}, {0, 2, 1}};
    add_f(&m, 3, t[0]);
    add_f(&m, 3, t[1]);
    for (int fmt = 0; fmt < NFMT; fmt++)
        expect_refused(write_mesh(f, "flat", &m, fmt), "the mesh encloses "
                       "no volume");
    // a tetrahedron and its inside-out copy: not flat, still no volume
    const double z[3] = {0, 0, 0};
    mesh a, b;
    mesh_tetra(&a, 0.5, 0.75, 1.25, z);
    b = a;
    mesh_flip(&b);
    for (int k = 0; k < b.nf; k++) {
        int g[3];
        for (int i = 0; i < 3; i++)
            g[i] = b.f[k][i] + a.nv;
        add_f(&a, 3, g);
    }
    for (int k = 0; k < b.nv; k++)
        add_v(&a, b.v[k][0], b.v[k][1], b.v[k][2]);
    expect_refused(write_mesh(f, "cancelled", &a, BIN), "encloses no "
                   "volume");
}

static void test_mesh_binary_errors(void **state)
{
    fx *f = *state;
    mesh m;
    mesh_box(&m, box_lo, box_s);
    size_t n;
    unsigned char *b = stl_binary(&m, "flexmill", &n);
    // 84 + 12 * 50 = 684 bytes cut to 674, room for 11 triangles
    const char *path = fx_path(f, "cut.STL");
    write_file(path, b, n - 10);
    expect_refused(path, ": a binary STL of 674 bytes must declare 11 "
                   "triangles, not 12 (truncated?)");
    // a NaN in triangle 3's first vertex
    put_le32(b + 84 + 2 * 50 + 12 + 4, 0x7fc00000u);
    path = fx_path(f, "nan.stl");
    write_file(path, b, n);
    expect_refused(path, ": triangle 3 of the binary STL has a coordinate "
                   "that is not a finite number");
    free(b);
    path = fx_path(f, "tiny.stl");
    write_text(path, "not a mesh");
    expect_refused(path, ": 10 bytes: too short for an STL");
}

static void test_mesh_ascii_errors(void **state)
{
    fx *f = *state;
    const char *path = fx_path(f, "badnum.stl");
    // "      vertex 0 0 x": the x in column 18 of line 6
    write_text(path, "solid bad\n"
                     "  facet normal 0 0 1\n"
                     "    outer loop\n"
                     "      vertex 0 0 0\n"
                     "      vertex 1 0 0\n"
                     "      vertex 0 0 x\n"
                     "    endloop\n"
                     "  endfacet\n"
                     "endsolid bad\n");
    expect_refused_at(path, 6, 18, "'x' is not a finite number");

    path = fx_path(f, "two.stl");
    write_text(path, "solid two\n"
                     "facet normal 0 0 1\n"
                     " outer loop\n"
                     "  vertex 0 0 0\n"
                     "  vertex 1 0 0\n"
                     " endloop\n"
                     "endfacet\n"
                     "endsolid two\n");
    expect_refused_at(path, 6, 2, "a facet with 2 vertices");

    path = fx_path(f, "four.stl");
    write_text(path, "solid four\n"
                     "facet normal 0 0 1\n"
                     "outer loop\n"
                     "vertex 0 0 0\n"
                     "vertex 1 0 0\n"
                     "vertex 1 1 0\n"
                     "\tvertex 0 1 0\n"
                     "endloop\n"
                     "endfacet\n"
                     "endsolid four\n");
    expect_refused_at(path, 7, 2, "a facet with more than 3 vertices");

    path = fx_path(f, "short.stl");
    write_text(path, "solid short\n"
                     "vertex 0 0\n"
                     "endsolid short\n");
    expect_refused_at(path, 2, 1, "a vertex outside an 'outer loop'");

    path = fx_path(f, "open.stl");
    write_text(path, "solid open\n"
                     "facet normal 0 0 1\n"
                     "outer loop\n"
                     "vertex 0 0 0\n");
    expect_refused(path, "the file ends inside a facet");

    path = fx_path(f, "empty.stl");
    write_text(path, "solid x\nendsolid x\n");
    expect_refused(path, ": the mesh has no triangle");
}

static void test_mesh_obj_errors(void **state)
{
    fx *f = *state;
    const char *path = fx_path(f, "v99.obj");
    write_text(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n");
    expect_refused_at(path, 4, 7, "'99' is no vertex defined before it "
                      "(3 so far)");
    // a negative index reaching before the first vertex
    path = fx_path(f, "neg.obj");
    write_text(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
    expect_refused_at(path, 4, 9, "'-4' is no vertex defined");
    path = fx_path(f, "badv.obj");
    write_text(path, "# x\nv 0 0.5.5 0\n");
    expect_refused_at(path, 2, 5, "'0.5.5' is not a finite number");
    path = fx_path(f, "edge.obj");
    write_text(path, "v 0 0 0\nv 1 0 0\nf 1 2\n");
    expect_refused_at(path, 3, 1, "a face with 2 vertices");
    path = fx_path(f, "nofaces.obj");
    write_text(path, "v 0 0 0\n");
    expect_refused(path, ": the mesh has no triangle");
}

static void test_mesh_unreadable(void **state)
{
    fx *f = *state;
    const char *path = fx_path(f, "missing.stl");
    expect_refused(path, ": cannot open: ");
    path = fx_path(f, "foo.dae");
    write_text(path, "<COLLADA/>\n");
    expect_refused(path, ": not an STL or OBJ mesh");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_primitives),
        cmocka_unit_test(test_place_translation),
        cmocka_unit_test(test_place_quarter_turns),
        cmocka_unit_test(test_place_general),
        cmocka_unit_test(test_add_boxes),
        cmocka_unit_test(test_add_zero),
        cmocka_unit_test_setup_teardown(test_mesh_box, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mesh_tetra, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mesh_tetra_affine, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_rotated, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mesh_prism, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mesh_flipped, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mesh_physical, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_not_closed, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_no_volume, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_binary_errors, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_ascii_errors, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_obj_errors, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_mesh_unreadable, setup,
                                        teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
