/* lapack.h: the LAPACK routines flexmill calls, with their Fortran
 * prototypes (Debian's liblapack-dev ships no C header for them).  A stage
 * that includes this links ${LAPACK_LIBRARIES}.  Matrices are column-major;
 * a symmetric matrix stored row-major is its own column-major form. */
#ifndef FM_LAPACK_H
#define FM_LAPACK_H

#ifdef __cplusplus
extern "C" {
#endif

/* Cholesky factorization and solve of an SPD matrix */
void dpotrf_(const char *uplo, const int *n, double *a, const int *lda,
             int *info);
void dpotrs_(const char *uplo, const int *n, const int *nrhs,
             const double *a, const int *lda, double *b, const int *ldb,
             int *info);
/* LU factorization, solve, and reciprocal condition number */
void dgetrf_(const int *m, const int *n, double *a, const int *lda,
             int *ipiv, int *info);
void dgetrs_(const char *trans, const int *n, const int *nrhs,
             const double *a, const int *lda, const int *ipiv, double *b,
             const int *ldb, int *info);
void dgecon_(const char *norm, const int *n, const double *a,
             const int *lda, const double *anorm, double *rcond,
             double *work, int *iwork, int *info);
/* BLAS: triangular solve with one right-hand side (what dpotrs does with
 * dtrsm, for less overhead at nrhs = 1) */
void dtrsv_(const char *uplo, const char *trans, const char *diag,
            const int *n, const double *a, const int *lda, double *x,
            const int *incx);
double dlange_(const char *norm, const int *m, const int *n, const double *a,
               const int *lda, double *work);

#ifdef __cplusplus
}
#endif

#endif
