/* se3.c: rotations and rigid transforms (conventions in se3.h).
 *
 * Everything about exp, log and J_r reduces to five scalar functions of
 * the angle theta = |phi|, with S = [phi]x and S^2 = phi phi^T - theta^2 I:
 *   exp(phi)  = I + A S + B S^2        A = sin t / t
 *   J_r(phi)  = I - B S + C S^2        B = (1 - cos t) / t^2
 *   J_r^-1    = I + S/2 + D S^2        C = (t - sin t) / t^3
 *   d/dt J_r  = -B' S - B [phid]x + C' S^2 + C ([phid]x S + S [phid]x)
 *                                      D = (1 - (t/2) cot(t/2)) / t^2
 * with B' = dB (phi . phid), C' = dC (phi . phid), dB = B'(t)/t and
 * dC = C'(t)/t.  Closed forms lose digits as theta -> 0 (differences of
 * nearly equal terms), so below theta = 0.5 each function is its Taylor
 * series in theta^2, truncated where the next term is below 1e-16
 * relative; above, the closed forms lose at most ~1e-13 relative.
 */
#include <math.h>
#include <string.h>

#include "base/se3.h"

//---- 3-vectors ----

// a . b
double fm_v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// |a|
double fm_v3_norm(const double a[3])
{
    return sqrt(fm_v3_dot(a, a));
}

// a x b, through locals so that out may alias a or b
void fm_v3_cross(const double a[3], const double b[3], double out[3])
{
    double c0 = a[1] * b[2] - a[2] * b[1];
    double c1 = a[2] * b[0] - a[0] * b[2];
    double c2 = a[0] * b[1] - a[1] * b[0];
    out[0] = c0;
    out[1] = c1;
    out[2] = c2;
}

// out = a + k b
static void v3_axpy(const double a[3], double k, const double b[3],
                    double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = a[i] + k * b[i];
}

//---- matrix products ----

// the identity
void fm_so3_eye(double R[9])
{
    static const double eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(R, eye, sizeof eye);
}

// the cross-product matrix of v
void fm_so3_skew(const double v[3], double S[9])
{
    double x = v[0], y = v[1], z = v[2];
    S[0] = 0;  S[1] = -z; S[2] = y;
    S[3] = z;  S[4] = 0;  S[5] = -x;
    S[6] = -y; S[7] = x;  S[8] = 0;
}

// a 3x3 matrix, transposed if t
static void mat3_load(const double M[9], int t, double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = t ? M[3 * j + i] : M[3 * i + j];
}

// C = op(A) op(B), op transposing when its flag is set: one body for the
// three products, on copies so that C may alias A or B and the product
// loop has no index arithmetic left to branch on
static void mat3_mul(const double A[9], int ta, const double B[9], int tb,
                     double C[9])
{
    double a[9], b[9];
    mat3_load(A, ta, a);
    mat3_load(B, tb, b);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] +
                           a[3 * i + 2] * b[6 + j];
}

// A B
void fm_so3_mul(const double A[9], const double B[9], double C[9])
{
    mat3_mul(A, 0, B, 0, C);
}

// A^T B
void fm_so3_tmul(const double A[9], const double B[9], double C[9])
{
    mat3_mul(A, 1, B, 0, C);
}

// A B^T
void fm_so3_mult(const double A[9], const double B[9], double C[9])
{
    mat3_mul(A, 0, B, 1, C);
}

// R v
void fm_so3_apply(const double R[9], const double v[3], double out[3])
{
    double o0 = R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    double o1 = R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    double o2 = R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
    out[0] = o0;
    out[1] = o1;
    out[2] = o2;
}

// R^T v
void fm_so3_tapply(const double R[9], const double v[3], double out[3])
{
    double o0 = R[0] * v[0] + R[3] * v[1] + R[6] * v[2];
    double o1 = R[1] * v[0] + R[4] * v[1] + R[7] * v[2];
    double o2 = R[2] * v[0] + R[5] * v[1] + R[8] * v[2];
    out[0] = o0;
    out[1] = o1;
    out[2] = o2;
}

//---- roll, pitch, yaw ----

// Rz(yaw) Ry(pitch) Rx(roll), written out (the generator's fm_rpy_to_rot)
void fm_so3_from_rpy(const double rpy[3], double R[9])
{
    double cr = cos(rpy[0]), sr = sin(rpy[0]);
    double cp = cos(rpy[1]), sp = sin(rpy[1]);
    double cy = cos(rpy[2]), sy = sin(rpy[2]);
    R[0] = cy * cp;
    R[1] = cy * sp * sr - sy * cr;
    R[2] = cy * sp * cr + sy * sr;
    R[3] = sy * cp;
    R[4] = sy * sp * sr + cy * cr;
    R[5] = sy * sp * cr - cy * sr;
    R[6] = -sp;
    R[7] = cp * sr;
    R[8] = cp * cr;
}

// Roll comes from what remains after undoing yaw: Rz(y)^T R = Ry(p) Rx(r),
// whose middle row is (0, cos r, -sin r) for any pitch.  Unlike
// atan2(R21, R22), which divides out cos(pitch), this stays exact near the
// gimbal lock: a yaw error there (~eps / cos p) changes the residual by
// only ~eps, so R(rpy(R)) = R to rounding for every R.
void fm_so3_to_rpy(const double R[9], double rpy[3])
{
    double cp = hypot(R[0], R[3]);
    double pitch = atan2(-R[6], cp);
    double yaw = cp > 1e-300 ? atan2(R[3], R[0]) : 0;
    double cy = cos(yaw), sy = sin(yaw);
    rpy[0] = atan2(sy * R[2] - cy * R[5], cy * R[4] - sy * R[1]);
    rpy[1] = pitch;
    rpy[2] = yaw;
}

//---- the scalar functions of the angle ----

#define SERIES_T2 0.25 // theta^2 below which the series are used
#define NSER 7

// Taylor coefficients in t = theta^2 of A, B, C, dB, dC, D
static const double ser_A[NSER] = {1, -1.0 / 6, 1.0 / 120, -1.0 / 5040,
    1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800};
static const double ser_B[NSER] = {1.0 / 2, -1.0 / 24, 1.0 / 720,
    -1.0 / 40320, 1.0 / 3628800, -1.0 / 479001600, 1.0 / 87178291200};
static const double ser_C[NSER] = {1.0 / 6, -1.0 / 120, 1.0 / 5040,
    -1.0 / 362880, 1.0 / 39916800, -1.0 / 6227020800, 1.0 / 1307674368000};
// dB = sum_k>=1 (-1)^k 2k t^(k-1) / (2k+2)!, dC likewise with (2k+3)!
static const double ser_dB[NSER] = {-2.0 / 24, 4.0 / 720, -6.0 / 40320,
    8.0 / 3628800, -10.0 / 479001600, 12.0 / 87178291200,
    -14.0 / 20922789888000};
static const double ser_dC[NSER] = {-2.0 / 120, 4.0 / 5040, -6.0 / 362880,
    8.0 / 39916800, -10.0 / 6227020800, 12.0 / 1307674368000,
    -14.0 / 355687428096000};
// D = sum_n>=1 |B_2n| t^(n-1) / (2n)!  (Bernoulli numbers)
static const double ser_D[NSER] = {1.0 / 12, 1.0 / 720, 1.0 / 30240,
    1.0 / 1209600, 1.0 / 47900160, 691.0 / 1307674368000,
    7.0 / 523069747200};

// a polynomial in t by Horner
static double series(const double c[NSER], double t)
{
    double s = c[NSER - 1];
    for (int k = NSER - 2; k >= 0; k--)
        s = s * t + c[k];
    return s;
}

// the coefficients at one angle; which ones are wanted is up to the caller,
// but sin and cos are computed once for all of them
typedef struct so3_coef {
    double t;             // theta^2
    double A, B, C;       // exp and J_r
    double dB, dC;        // their derivatives over theta
} so3_coef;

// A, B, C, dB, dC at |phi|: series near 0, closed forms beyond
static void coef(const double phi[3], so3_coef *c)
{
    double t = fm_v3_dot(phi, phi);
    c->t = t;
    if (t < SERIES_T2) {
        c->A = series(ser_A, t);
        c->B = series(ser_B, t);
        c->C = series(ser_C, t);
        c->dB = series(ser_dB, t);
        c->dC = series(ser_dC, t);
        return;
    }
    // of the half angle: sin = 2 sh ch, and 1 - cos = 2 sh^2 without the
    // cancellation of 1 - cos
    double th = sqrt(t), sh = sin(0.5 * th), ch = cos(0.5 * th);
    c->A = 2 * sh * ch / th;
    c->B = 2 * sh * sh / t;
    c->C = (1 - c->A) / t;
    c->dB = (c->A - 2 * c->B) / t;
    c->dC = (c->B - 3 * c->C) / t;
}

// M = a I + b S + c phi phi^T: the shape of exp, J_r and J_r^-1, because
// S^2 = phi phi^T - theta^2 I
static void so3_poly(const double phi[3], double a, double b, double c,
                     double M[9])
{
    double x = phi[0], y = phi[1], z = phi[2];
    double xy = c * x * y, xz = c * x * z, yz = c * y * z;
    M[0] = a + c * x * x; M[1] = xy - b * z;      M[2] = xz + b * y;
    M[3] = xy + b * z;    M[4] = a + c * y * y;   M[5] = yz - b * x;
    M[6] = xz - b * y;    M[7] = yz + b * x;      M[8] = a + c * z * z;
}

//---- exp, log, Jacobians ----

// Rodrigues: I + A S + B S^2
void fm_so3_exp(const double phi[3], double R[9])
{
    so3_coef c;
    coef(phi, &c);
    so3_poly(phi, 1 - c.B * c.t, c.A, c.B, R);
}

// Through the unit quaternion, built from the largest of w, x, y, z
// (Shepperd): the square root is then taken of a number >= 1/4, so no
// branch loses accuracy, near pi included, where the axis comes from the
// symmetric part of R instead of the vanishing antisymmetric one.
void fm_so3_log(const double R[9], double phi[3])
{
    double tr = R[0] + R[4] + R[8], q[4]; // w, x, y, z
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        double r = 2 * sqrt(1 + tr); // 4 w
        q[0] = r / 4;
        q[1] = (R[7] - R[5]) / r;
        q[2] = (R[2] - R[6]) / r;
        q[3] = (R[3] - R[1]) / r;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        double r = 2 * sqrt(1 + R[0] - R[4] - R[8]); // 4 x
        q[0] = (R[7] - R[5]) / r;
        q[1] = r / 4;
        q[2] = (R[1] + R[3]) / r;
        q[3] = (R[2] + R[6]) / r;
    } else if (R[4] >= R[8]) {
        double r = 2 * sqrt(1 - R[0] + R[4] - R[8]); // 4 y
        q[0] = (R[2] - R[6]) / r;
        q[1] = (R[1] + R[3]) / r;
        q[2] = r / 4;
        q[3] = (R[5] + R[7]) / r;
    } else {
        double r = 2 * sqrt(1 - R[0] - R[4] + R[8]); // 4 z
        q[0] = (R[3] - R[1]) / r;
        q[1] = (R[2] + R[6]) / r;
        q[2] = (R[5] + R[7]) / r;
        q[3] = r / 4;
    }
    if (q[0] < 0) // the angle in [0, pi]
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
    double s = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    // phi = axis * 2 atan2(s, w); 2 atan2(s, w) / s -> 2 / w as s -> 0,
    // with error s^2 / 3 < 1e-16 below the switch
    double k = s > 1e-8 ? 2 * atan2(s, q[0]) / s : 2 / q[0];
    for (int i = 0; i < 3; i++)
        phi[i] = k * q[i + 1];
}

// J_r = I - B S + C S^2
void fm_so3_jr(const double phi[3], double J[9])
{
    so3_coef c;
    coef(phi, &c);
    so3_poly(phi, 1 - c.C * c.t, -c.B, c.C, J);
}

// J_r^-1 = I + S/2 + D S^2; D has its own series (radius 2 pi)
void fm_so3_jr_inv(const double phi[3], double Ji[9])
{
    double t = fm_v3_dot(phi, phi), D;
    if (t < SERIES_T2) {
        D = series(ser_D, t);
    } else {
        double h = 0.5 * sqrt(t); // D = (1 - h cot h) / t
        D = (1 - h * cos(h) / sin(h)) / t;
    }
    so3_poly(phi, 1 - D * t, 0.5, D, Ji);
}

// (d/dt J_r) u: the five terms of the header comment
void fm_so3_jr_dot(const double phi[3], const double phid[3],
                   const double u[3], double out[3])
{
    so3_coef c;
    coef(phi, &c);
    double pp = fm_v3_dot(phi, phid);
    double Su[3], SSu[3], Tu[3], TSu[3], STu[3];
    fm_v3_cross(phi, u, Su);
    fm_v3_cross(phi, Su, SSu);
    fm_v3_cross(phid, u, Tu);
    fm_v3_cross(phid, Su, TSu);
    fm_v3_cross(phi, Tu, STu);
    for (int i = 0; i < 3; i++)
        out[i] = -c.dB * pp * Su[i] - c.B * Tu[i] + c.dC * pp * SSu[i] +
                 c.C * (TSu[i] + STu[i]);
}

// wb = J_r phid.  wbd = J_r phidd + (d/dt J_r) phid, where [phid]x phid = 0
// removes two of the five terms of d/dt J_r.
void fm_so3_exp_d2(const double phi[3], const double phid[3],
                   const double phidd[3], double R[9], double wb[3],
                   double wbd[3])
{
    so3_coef c;
    coef(phi, &c);
    double pp = fm_v3_dot(phi, phid);
    double Sv[3], SSv[3], TSv[3], Sa[3], SSa[3];
    fm_v3_cross(phi, phid, Sv);
    fm_v3_cross(phi, Sv, SSv);
    fm_v3_cross(phid, Sv, TSv);
    fm_v3_cross(phi, phidd, Sa);
    fm_v3_cross(phi, Sa, SSa);
    double w[3], wd[3];
    for (int i = 0; i < 3; i++) {
        w[i] = phid[i] - c.B * Sv[i] + c.C * SSv[i];
        wd[i] = phidd[i] - c.B * Sa[i] + c.C * SSa[i] // J_r phidd
                - c.dB * pp * Sv[i] + c.dC * pp * SSv[i] + c.C * TSv[i];
    }
    so3_poly(phi, 1 - c.B * c.t, c.A, c.B, R);
    memcpy(wb, w, sizeof w);
    memcpy(wbd, wd, sizeof wd);
}

// distance from SO(3): R R^T - I and det R - 1; NaN counts as infinitely far
double fm_so3_ortho_err(const double R[9])
{
    double E[9], e = 0;
    mat3_mul(R, 0, R, 1, E);
    for (int i = 0; i < 9; i++)
        e = fmax(e, fabs(E[i] - (i % 4 == 0)));
    double det = R[0] * (R[4] * R[8] - R[5] * R[7]) -
                 R[1] * (R[3] * R[8] - R[5] * R[6]) +
                 R[2] * (R[3] * R[7] - R[4] * R[6]);
    e = fmax(e, fabs(det - 1));
    return isnan(det) ? INFINITY : e; // fmax would drop a NaN
}

//---- poses ----

// T = (p, R)
void fm_se3_make(const double p[3], const double R[9], double T[12])
{
    memmove(T, p, 3 * sizeof *T);
    memmove(T + 3, R, 9 * sizeof *T);
}

// T from a placement: xyz, then rpy
void fm_se3_from_xyzrpy(const double xyzrpy[6], double T[12])
{
    double R[9];
    fm_so3_from_rpy(xyzrpy + 3, R);
    memmove(T, xyzrpy, 3 * sizeof *T);
    memcpy(T + 3, R, sizeof R);
}

// A B = (R_A p_B + p_A, R_A R_B)
void fm_se3_mul(const double A[12], const double B[12], double C[12])
{
    double p[3], R[9];
    fm_so3_apply(A + 3, B, p);
    v3_axpy(A, 1, p, p);
    mat3_mul(A + 3, 0, B + 3, 0, R);
    memcpy(C, p, sizeof p);
    memcpy(C + 3, R, sizeof R);
}

// A^-1 = (-R^T p, R^T)
void fm_se3_inv(const double A[12], double Ai[12])
{
    double p[3], R[9];
    fm_so3_tapply(A + 3, A, p);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = A[3 + 3 * j + i];
    for (int i = 0; i < 3; i++)
        Ai[i] = -p[i];
    memcpy(Ai + 3, R, sizeof R);
}

// R x + p
void fm_se3_apply(const double T[12], const double x[3], double y[3])
{
    double r[3];
    fm_so3_apply(T + 3, x, r);
    v3_axpy(T, 1, r, y);
}
