/* test_se3.c: SO(3)/SE(3) helpers: exp/log round trips near 0 and pi,
 * roll-pitch-yaw both ways and through the gimbal lock, J_r, its inverse
 * and its derivative against finite differences and against closed forms
 * in long double, and pose algebra. */
#include "fmtest.h"

#include <math.h>
#include <string.h>

#include "base/se3.h"

//---- helpers ----

// max |A - B| over n entries
static double maxdiff(const double *a, const double *b, int n)
{
    double e = 0;
    for (int i = 0; i < n; i++)
        e = fmax(e, fabs(a[i] - b[i]));
    return e;
}

static void expect_near(const double *a, const double *b, int n, double tol,
                        const char *what)
{
    double e = maxdiff(a, b, n);
    if (!(e <= tol))
        fail_msg("%s: differ by %.3g (allowed %.3g)", what, e, tol);
}

// a random unit vector times angle
static void rand_rotvec(uint64_t *s, double angle, double phi[3])
{
    double u[3], n;
    do {
        for (int i = 0; i < 3; i++)
            u[i] = fm_test_rand(s, -1, 1);
        n = fm_v3_norm(u);
    } while (n < 0.1 || n > 1);
    for (int i = 0; i < 3; i++)
        phi[i] = u[i] / n * angle;
}

// the vector of a skew matrix's antisymmetric part
static void vee(const double M[9], double v[3])
{
    v[0] = 0.5 * (M[7] - M[5]);
    v[1] = 0.5 * (M[2] - M[6]);
    v[2] = 0.5 * (M[3] - M[1]);
}

// angles that exercise every branch: 0, the series, its switch at 0.5,
// the closed forms, and the approach to pi
static const double angles[] = {
    0, 1e-300, 1e-12, 1e-8, 1e-5, 1e-3, 0.1, 0.3, 0.4999999, 0.5,
    0.5000001, 0.7, 1, 1.5, 2, 2.5, 3, M_PI - 1e-3, M_PI - 1e-5,
    M_PI - 1e-8, M_PI - 1e-12};
#define NANG (int)(sizeof angles / sizeof *angles)

//---- exp and log ----

static void test_exp_log(void **state)
{
    (void)state;
    uint64_t s = 7;
    double R[9], phi[3], back[9], phi2[3];
    fm_so3_eye(R);
    fm_so3_log(R, phi);
    assert_true(phi[0] == 0 && phi[1] == 0 && phi[2] == 0);
    for (int rep = 0; rep < 40; rep++)
        for (int k = 0; k < NANG; k++) {
            rand_rotvec(&s, angles[k], phi);
            fm_so3_exp(phi, R);
            assert_true(fm_so3_ortho_err(R) < 4e-15);
            fm_so3_log(R, phi2);
            fm_so3_exp(phi2, back);
            expect_near(R, back, 9, 2e-15, "exp(log R)");
            // log is the inverse of exp below pi; at pi both signs hold
            expect_near(phi, phi2, 3, 1e-14, "log(exp phi)");
        }
    // exactly pi about an axis, both signs give the same R
    for (int ax = 0; ax < 3; ax++) {
        double p[3] = {0, 0, 0};
        p[ax] = M_PI;
        fm_so3_exp(p, R);
        fm_so3_log(R, phi2);
        assert_close(fm_v3_norm(phi2), M_PI, 1e-15, 0);
        fm_so3_exp(phi2, back);
        expect_near(R, back, 9, 2e-15, "exp(log R) at pi");
    }
    // rotations from elsewhere: random rpy, and a diagonal one (angle pi)
    for (int rep = 0; rep < 500; rep++) {
        double rpy[3] = {fm_test_rand(&s, -M_PI, M_PI),
                         fm_test_rand(&s, -M_PI_2, M_PI_2),
                         fm_test_rand(&s, -M_PI, M_PI)};
        fm_so3_from_rpy(rpy, R);
        fm_so3_log(R, phi2);
        assert_true(fm_v3_norm(phi2) <= M_PI);
        fm_so3_exp(phi2, back);
        expect_near(R, back, 9, 2e-15, "exp(log R), R from rpy");
    }
    double D[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    fm_so3_log(D, phi2);
    assert_close(fabs(phi2[0]), M_PI, 1e-15, 0);
    assert_true(phi2[1] == 0 && phi2[2] == 0);
}

// exp against Rodrigues written out for one axis, and composition rules
static void test_exp_values(void **state)
{
    (void)state;
    double a = 0.7, R[9], phi[3] = {0, 0, a};
    fm_so3_exp(phi, R);
    double Rz[9] = {cos(a), -sin(a), 0, sin(a), cos(a), 0, 0, 0, 1};
    expect_near(R, Rz, 9, 4e-16, "exp about z");
    // exp(phi) exp(-phi) = I, and the same axis adds angles
    double A[9], B[9], C[9], eye[9];
    double p1[3] = {0.3, -0.2, 0.9}, p2[3] = {-0.3, 0.2, -0.9};
    fm_so3_eye(eye);
    fm_so3_exp(p1, A);
    fm_so3_exp(p2, B);
    fm_so3_mul(A, B, C);
    expect_near(C, eye, 9, 1e-15, "exp(phi) exp(-phi)");
    fm_so3_tmul(A, A, C);
    expect_near(C, eye, 9, 1e-15, "R^T R");
    fm_so3_mult(A, A, C);
    expect_near(C, eye, 9, 1e-15, "R R^T");
    double h[3] = {0.15, -0.1, 0.45};
    fm_so3_exp(h, B);
    fm_so3_mul(B, B, C);
    expect_near(C, A, 9, 1e-15, "exp(phi/2)^2");
    // products may alias their inputs
    memcpy(C, B, sizeof C);
    fm_so3_mul(C, C, C);
    expect_near(C, A, 9, 1e-15, "aliased product");
    // R v and R^T v; skew
    double v[3] = {1, 2, 3}, Rv[3], back[3], S[9], Sv[3], x[3];
    fm_so3_apply(A, v, Rv);
    fm_so3_tapply(A, Rv, back);
    expect_near(back, v, 3, 1e-15, "R^T R v");
    fm_so3_skew(p1, S);
    fm_so3_apply(S, v, Sv);
    fm_v3_cross(p1, v, x);
    expect_near(Sv, x, 3, 0, "skew");
    assert_true(fm_v3_dot(p1, v) == 0.3 - 0.4 + 2.7);
}

static void test_ortho_err(void **state)
{
    (void)state;
    double R[9], phi[3] = {0.4, 1.1, -2.0};
    fm_so3_exp(phi, R);
    assert_true(fm_so3_ortho_err(R) < 4e-15);
    double S[9];
    for (int i = 0; i < 9; i++)
        S[i] = R[i] * (1 + 1e-6);
    assert_close(fm_so3_ortho_err(S), 3e-6, 1e-3, 0); // det = (1+1e-6)^3
    double M[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1}; // a reflection
    assert_true(fm_so3_ortho_err(M) >= 2);
    M[8] = NAN;
    assert_true(isinf(fm_so3_ortho_err(M)));
}

//---- roll, pitch, yaw ----

static void test_rpy(void **state)
{
    (void)state;
    uint64_t s = 11;
    // the URDF convention Rz(yaw) Ry(pitch) Rx(roll), built by exp
    double rpy[3] = {0.3, -0.5, 1.2}, R[9], E[9], Ex[9], Ey[9], Ez[9];
    double ax[3] = {0.3, 0, 0}, ay[3] = {0, -0.5, 0}, az[3] = {0, 0, 1.2};
    fm_so3_exp(ax, Ex);
    fm_so3_exp(ay, Ey);
    fm_so3_exp(az, Ez);
    fm_so3_mul(Ey, Ex, E);
    fm_so3_mul(Ez, E, E);
    fm_so3_from_rpy(rpy, R);
    expect_near(R, E, 9, 1e-15, "rpy convention");
    // round trip of the angles away from the gimbal lock
    for (int rep = 0; rep < 1000; rep++) {
        double a[3] = {fm_test_rand(&s, -3.1, 3.1),
                       fm_test_rand(&s, -1.5, 1.5),
                       fm_test_rand(&s, -3.1, 3.1)}, b[3];
        fm_so3_from_rpy(a, R);
        fm_so3_to_rpy(R, b);
        expect_near(a, b, 3, 1e-13, "rpy(R(rpy))");
    }
    // round trip of the matrix everywhere, the lock and its edge included.
    // R goes through a random rotation and back, so that its entries carry
    // absolute rounding as computed ones do, which atan2(R21, R22) would
    // divide by cos(pitch)
    const double pitches[] = {M_PI_2, -M_PI_2, M_PI_2 - 1e-9,
                              -M_PI_2 + 1e-12, M_PI_2 - 1e-6, 0.3};
    for (int k = 0; k < 6; k++)
        for (int rep = 0; rep < 50; rep++) {
            double a[3] = {fm_test_rand(&s, -3, 3), pitches[k],
                           fm_test_rand(&s, -3, 3)}, b[3], R2[9], q[3];
            fm_so3_from_rpy(a, R);
            rand_rotvec(&s, 2, q);
            fm_so3_exp(q, E);
            fm_so3_tmul(E, R, R);
            fm_so3_mul(E, R, R);
            fm_so3_to_rpy(R, b);
            fm_so3_from_rpy(b, R2);
            expect_near(R, R2, 9, 2e-15, "R(rpy(R)) near the lock");
        }
}

//---- Jacobians ----

// column k of J_r from central differences: J_r e_k = vee(R^T dR/dphi_k)
static void jr_fd(const double phi[3], double J[9])
{
    double h = 1e-6, R[9], Rp[9], Rm[9], D[9], M[9], c[3];
    fm_so3_exp(phi, R);
    for (int k = 0; k < 3; k++) {
        double p[3], m[3];
        memcpy(p, phi, sizeof p);
        memcpy(m, phi, sizeof m);
        p[k] += h;
        m[k] -= h;
        fm_so3_exp(p, Rp);
        fm_so3_exp(m, Rm);
        for (int i = 0; i < 9; i++)
            D[i] = (Rp[i] - Rm[i]) / (2 * h);
        fm_so3_tmul(R, D, M);
        vee(M, c);
        for (int i = 0; i < 3; i++)
            J[3 * i + k] = c[i];
    }
}

static void test_jr_fd(void **state)
{
    (void)state;
    uint64_t s = 3;
    for (int rep = 0; rep < 10; rep++)
        for (int k = 0; k < NANG; k++) {
            double phi[3], J[9], Jfd[9], Ji[9], P[9], eye[9];
            rand_rotvec(&s, angles[k], phi);
            fm_so3_jr(phi, J);
            jr_fd(phi, Jfd);
            expect_near(J, Jfd, 9, 1e-9, "J_r vs finite differences");
            fm_so3_jr_inv(phi, Ji);
            fm_so3_mul(Ji, J, P);
            fm_so3_eye(eye);
            expect_near(P, eye, 9, 1e-13, "J_r^-1 J_r");
        }
}

// (d/dt J_r) u along phi + t phid, and the second-order motion of
// exp(phi(t)) along phi + t phid + t^2/2 phidd, by central differences
static void test_jr_dot_fd(void **state)
{
    (void)state;
    uint64_t s = 5;
    double h = 1e-6;
    for (int rep = 0; rep < 10; rep++)
        for (int k = 0; k < NANG; k++) {
            double phi[3], pd[3], pdd[3], u[3], out[3];
            rand_rotvec(&s, angles[k], phi);
            rand_rotvec(&s, fm_test_rand(&s, 0.1, 2), pd);
            rand_rotvec(&s, fm_test_rand(&s, 0.1, 2), pdd);
            rand_rotvec(&s, 1, u);
            fm_so3_jr_dot(phi, pd, u, out);
            double a[3], b[3], Ja[9], Jb[9], ua[3], ub[3], fd[3];
            for (int i = 0; i < 3; i++) {
                a[i] = phi[i] + h * pd[i];
                b[i] = phi[i] - h * pd[i];
            }
            fm_so3_jr(a, Ja);
            fm_so3_jr(b, Jb);
            fm_so3_apply(Ja, u, ua);
            fm_so3_apply(Jb, u, ub);
            for (int i = 0; i < 3; i++)
                fd[i] = (ua[i] - ub[i]) / (2 * h);
            expect_near(out, fd, 3, 1e-8, "d/dt J_r u");

            double R[9], wb[3], wbd[3], E[9], J[9], Jw[3];
            fm_so3_exp_d2(phi, pd, pdd, R, wb, wbd);
            fm_so3_exp(phi, E);
            expect_near(R, E, 9, 1e-16, "exp_d2 R");
            fm_so3_jr(phi, J);
            fm_so3_apply(J, pd, Jw);
            expect_near(wb, Jw, 3, 1e-15, "exp_d2 wb");
            // wb(t) = J_r(phi(t)) phid(t)
            double w2[2][3];
            for (int sg = 0; sg < 2; sg++) {
                double tt = sg ? -h : h, p[3], v[3], Jt[9];
                for (int i = 0; i < 3; i++) {
                    p[i] = phi[i] + tt * pd[i] + 0.5 * tt * tt * pdd[i];
                    v[i] = pd[i] + tt * pdd[i];
                }
                fm_so3_jr(p, Jt);
                fm_so3_apply(Jt, v, w2[sg]);
            }
            for (int i = 0; i < 3; i++)
                fd[i] = (w2[0][i] - w2[1][i]) / (2 * h);
            expect_near(wbd, fd, 3, 1e-8, "exp_d2 wbd");
            // and wb is the body rate of exp(phi(t)) itself
            double Rp[9], Rm[9], D[9], M[9], c[3];
            for (int sg = 0; sg < 2; sg++) {
                double tt = sg ? -h : h, p[3];
                for (int i = 0; i < 3; i++)
                    p[i] = phi[i] + tt * pd[i] + 0.5 * tt * tt * pdd[i];
                fm_so3_exp(p, sg ? Rm : Rp);
            }
            for (int i = 0; i < 9; i++)
                D[i] = (Rp[i] - Rm[i]) / (2 * h);
            fm_so3_tmul(R, D, M);
            vee(M, c);
            expect_near(wb, c, 3, 1e-8, "wb = vee(R^T dR/dt)");
        }
}

// The series below theta = 0.5 against the closed forms evaluated in long
// double (where their cancellation costs < 1e-15 at these angles): a wrong
// Taylor coefficient shows here, far below finite-difference accuracy.
static void test_series_exact(void **state)
{
    (void)state;
    const double th[] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.49, 0.4999999,
                         0.5000001, 0.6, 1, 2, 3};
    uint64_t s = 9;
    for (int k = 0; k < (int)(sizeof th / sizeof *th); k++) {
        long double t = th[k], t2 = t * t;
        long double A = sinl(t) / t, B = (1 - cosl(t)) / t2;
        long double C = (t - sinl(t)) / (t2 * t);
        long double dB = (A - 2 * B) / t2, dC = (B - 3 * C) / t2;
        long double D = (1 - (t / 2) * cosl(t / 2) / sinl(t / 2)) / t2;
        double phi[3], pd[3], u[3];
        rand_rotvec(&s, th[k], phi);
        rand_rotvec(&s, 1, pd);
        rand_rotvec(&s, 1, u);
        double S[9], S2[9], eye[9], ER[9], EJ[9], EJi[9];
        fm_so3_skew(phi, S);
        fm_so3_mul(S, S, S2);
        fm_so3_eye(eye);
        for (int i = 0; i < 9; i++) {
            ER[i] = (double)(eye[i] + A * S[i] + B * S2[i]);
            EJ[i] = (double)(eye[i] - B * S[i] + C * S2[i]);
            EJi[i] = (double)(eye[i] + 0.5L * S[i] + D * S2[i]);
        }
        double R[9], J[9], Ji[9];
        fm_so3_exp(phi, R);
        fm_so3_jr(phi, J);
        fm_so3_jr_inv(phi, Ji);
        expect_near(R, ER, 9, 1e-15, "exp vs long double");
        expect_near(J, EJ, 9, 1e-15, "J_r vs long double");
        expect_near(Ji, EJi, 9, 1e-15, "J_r^-1 vs long double");
        // d/dt J_r u = -dB pp S u - B pd x u + dC pp S^2 u
        //              + C (pd x (phi x u) + phi x (pd x u))
        long double pp = (long double)fm_v3_dot(phi, pd);
        double Su[3], SSu[3], Tu[3], TSu[3], STu[3], out[3];
        fm_v3_cross(phi, u, Su);
        fm_v3_cross(phi, Su, SSu);
        fm_v3_cross(pd, u, Tu);
        fm_v3_cross(pd, Su, TSu);
        fm_v3_cross(phi, Tu, STu);
        fm_so3_jr_dot(phi, pd, u, out);
        for (int i = 0; i < 3; i++) {
            double e = (double)(-dB * pp * Su[i] - B * Tu[i] +
                                dC * pp * SSu[i] + C * (TSu[i] + STu[i]));
            if (!(fabs(out[i] - e) <= 1e-15))
                fail_msg("d/dt J_r at theta %g: %.17g vs %.17g", th[k],
                         out[i], e);
        }
    }
}

//---- poses ----

static void test_pose(void **state)
{
    (void)state;
    double xa[6] = {0.1, -0.2, 0.3, 0.5, -0.4, 2.0};
    double xb[6] = {-1, 0.5, 0.25, -2.5, 1.2, 0.1};
    double A[12], B[12], C[12], Ai[12], I[12], x[3] = {0.3, 0.7, -0.1};
    fm_se3_from_xyzrpy(xa, A);
    fm_se3_from_xyzrpy(xb, B);
    assert_true(A[0] == 0.1 && A[1] == -0.2 && A[2] == 0.3);
    fm_se3_mul(A, B, C);
    double y1[3], y2[3], y3[3];
    fm_se3_apply(C, x, y1);
    fm_se3_apply(B, x, y2);
    fm_se3_apply(A, y2, y3);
    expect_near(y1, y3, 3, 1e-15, "(A B) x = A (B x)");
    fm_se3_inv(A, Ai);
    fm_se3_mul(Ai, A, I);
    double id[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    expect_near(I, id, 12, 1e-15, "A^-1 A");
    fm_se3_mul(A, Ai, I);
    expect_near(I, id, 12, 1e-15, "A A^-1");
    // aliasing: in place inverse and product
    memcpy(C, A, sizeof C);
    fm_se3_inv(C, C);
    expect_near(C, Ai, 12, 0, "in-place inverse");
    fm_se3_mul(C, A, C);
    expect_near(C, id, 12, 1e-15, "in-place product");
    double T[12], R[9];
    fm_so3_from_rpy(xa + 3, R);
    fm_se3_make(xa, R, T);
    expect_near(T, A, 12, 0, "make");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exp_log),
        cmocka_unit_test(test_exp_values),
        cmocka_unit_test(test_ortho_err),
        cmocka_unit_test(test_rpy),
        cmocka_unit_test(test_jr_fd),
        cmocka_unit_test(test_jr_dot_fd),
        cmocka_unit_test(test_series_exact),
        cmocka_unit_test(test_pose),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
