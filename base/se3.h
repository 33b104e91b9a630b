/* se3.h: small SO(3) and SE(3) math shared by the trajectory, the inverse
 * kinematics and the stock placement.
 *
 * Conventions (those of the generated FM_TCP_POSE):
 *  - a rotation is 9 doubles, row-major: R[3*i + j] = R_ij;
 *  - a pose is 12 doubles: position p[3], then R[9];
 *  - roll-pitch-yaw is URDF's fixed-axis convention
 *    R = Rz(yaw) Ry(pitch) Rx(roll), angles in rad;
 *  - a rotation vector phi (axis times angle) maps to R by exp; log returns
 *    the one with angle in [0, pi];
 *  - J_r is the right Jacobian: d/dt exp(phi) = exp(phi) [J_r(phi) phid]x,
 *    so J_r(phi) phid is the angular velocity in the rotated (body) frame.
 *
 * Nothing allocates; every output may alias an input.
 */
#ifndef FM_SE3_H
#define FM_SE3_H

#ifdef __cplusplus
extern "C" {
#endif

/*---- 3-vectors ----*/

double fm_v3_dot(const double a[3], const double b[3]);
double fm_v3_norm(const double a[3]);
/* out = a x b */
void fm_v3_cross(const double a[3], const double b[3], double out[3]);

/*---- rotations ----*/

void fm_so3_eye(double R[9]);
/* S = [v]x, so that S u = v x u */
void fm_so3_skew(const double v[3], double S[9]);
/* C = A B */
void fm_so3_mul(const double A[9], const double B[9], double C[9]);
/* C = A^T B */
void fm_so3_tmul(const double A[9], const double B[9], double C[9]);
/* C = A B^T */
void fm_so3_mult(const double A[9], const double B[9], double C[9]);
/* out = R v */
void fm_so3_apply(const double R[9], const double v[3], double out[3]);
/* out = R^T v */
void fm_so3_tapply(const double R[9], const double v[3], double out[3]);

/* R = Rz(rpy[2]) Ry(rpy[1]) Rx(rpy[0]) */
void fm_so3_from_rpy(const double rpy[3], double R[9]);
/* the inverse: pitch in [-pi/2, pi/2], roll and yaw in [-pi, pi]; at
 * pitch = +-pi/2 the yaw is 0 and the roll takes the whole turn */
void fm_so3_to_rpy(const double R[9], double rpy[3]);

/* R = exp([phi]x) */
void fm_so3_exp(const double phi[3], double R[9]);
/* phi with exp(phi) = R and |phi| in [0, pi]; at exactly pi either sign */
void fm_so3_log(const double R[9], double phi[3]);
/* the right Jacobian J_r(phi) and its inverse (|phi| < 2 pi) */
void fm_so3_jr(const double phi[3], double J[9]);
void fm_so3_jr_inv(const double phi[3], double Ji[9]);
/* out = (d/dt J_r(phi(t))) u, for phi moving at phid */
void fm_so3_jr_dot(const double phi[3], const double phid[3],
                   const double u[3], double out[3]);
/* a rotation exp(phi(t)) to second order: R = exp(phi), and its body-frame
 * angular velocity wb = J_r phid and acceleration wbd = d/dt wb, exactly
 * (one sin and one cos for all of it) */
void fm_so3_exp_d2(const double phi[3], const double phid[3],
                   const double phidd[3], double R[9], double wb[3],
                   double wbd[3]);

/* how far R is from a rotation: max(|R R^T - I|_max, |det R - 1|) */
double fm_so3_ortho_err(const double R[9]);

/*---- poses: p[3], R[9] ----*/

/* T from p and R */
void fm_se3_make(const double p[3], const double R[9], double T[12]);
/* T from xyz (m) and rpy (rad), as a job's placement[6] */
void fm_se3_from_xyzrpy(const double xyzrpy[6], double T[12]);
/* C = A B: first B, then A (frames compose left to right) */
void fm_se3_mul(const double A[12], const double B[12], double C[12]);
/* Ai = A^-1 */
void fm_se3_inv(const double A[12], double Ai[12]);
/* y = R x + p */
void fm_se3_apply(const double T[12], const double x[3], double y[3]);

#ifdef __cplusplus
}
#endif

#endif
