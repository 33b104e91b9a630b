/* nvec.c: lean versions of the serial N_Vector operations IDA calls at
 * every step.
 *
 * IDA makes about 45 vector operations per step on the TX200's state of 80
 * entries.  Debian's libsundials runs each through its profiling and
 * dispatch layers: N_VWrmsNorm takes about 375 ns on 80 entries, ten times
 * the loop itself, and IDA calls it ten times a step.  The SUNDIALS vector
 * interface exists to be replaced, so the operations below swap in for
 * the serial ones in a vector's table (clones inherit it).
 *
 * Every operation computes exactly what the serial implementation does,
 * element by element in the same order and with the same special cases
 * (a*(x+y) for a == b is not a*x + a*y in floating point), so a run gives
 * the same bits with or without them.
 */
#include <math.h>

#include <nvector/nvector_serial.h>

#include "sim/nvec.h"

#define LEN(v) NV_LENGTH_S(v)
#define DATA(v) NV_DATA_S(v)

static void lin_sum(sunrealtype a, N_Vector xv, sunrealtype b, N_Vector yv,
                    N_Vector zv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv), *y = DATA(yv);
    sunrealtype *z = DATA(zv);
    if ((b == 1 && zv == yv) || (a == 1 && zv == xv)) {
        // z += c w, the serial axpy with its own +1/-1 cases
        sunrealtype c = zv == yv && b == 1 ? a : b;
        const sunrealtype *w = zv == yv && b == 1 ? x : y;
        if (c == 1)
            for (sunindextype i = 0; i < n; i++)
                z[i] += w[i];
        else if (c == -1)
            for (sunindextype i = 0; i < n; i++)
                z[i] -= w[i];
        else
            for (sunindextype i = 0; i < n; i++)
                z[i] += c * w[i];
        return;
    }
    if (a == 1 && b == 1) {
        for (sunindextype i = 0; i < n; i++)
            z[i] = x[i] + y[i];
    } else if ((a == 1 && b == -1) || (a == -1 && b == 1)) {
        const sunrealtype *p = a == 1 ? x : y, *m = a == 1 ? y : x;
        for (sunindextype i = 0; i < n; i++)
            z[i] = p[i] - m[i];
    } else if (a == 1 || b == 1) {
        sunrealtype c = a == 1 ? b : a;
        const sunrealtype *v1 = a == 1 ? y : x, *v2 = a == 1 ? x : y;
        for (sunindextype i = 0; i < n; i++)
            z[i] = c * v1[i] + v2[i];
    } else if (a == -1 || b == -1) {
        sunrealtype c = a == -1 ? b : a;
        const sunrealtype *v1 = a == -1 ? y : x, *v2 = a == -1 ? x : y;
        for (sunindextype i = 0; i < n; i++)
            z[i] = c * v1[i] - v2[i];
    } else if (a == b) {
        for (sunindextype i = 0; i < n; i++)
            z[i] = a * (x[i] + y[i]);
    } else if (a == -b) {
        for (sunindextype i = 0; i < n; i++)
            z[i] = a * (x[i] - y[i]);
    } else {
        for (sunindextype i = 0; i < n; i++)
            z[i] = a * x[i] + b * y[i];
    }
}

static void set_const(sunrealtype c, N_Vector zv)
{
    sunindextype n = LEN(zv);
    sunrealtype *z = DATA(zv);
    for (sunindextype i = 0; i < n; i++)
        z[i] = c;
}

static void scale(sunrealtype c, N_Vector xv, N_Vector zv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv);
    sunrealtype *z = DATA(zv);
    for (sunindextype i = 0; i < n; i++)
        z[i] = c * x[i];
}

static void vabs(N_Vector xv, N_Vector zv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv);
    sunrealtype *z = DATA(zv);
    for (sunindextype i = 0; i < n; i++)
        z[i] = fabs(x[i]);
}

static void inv(N_Vector xv, N_Vector zv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv);
    sunrealtype *z = DATA(zv);
    for (sunindextype i = 0; i < n; i++)
        z[i] = 1 / x[i];
}

static sunrealtype wsqr_sum(N_Vector xv, N_Vector wv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv), *w = DATA(wv);
    sunrealtype sum = 0;
    for (sunindextype i = 0; i < n; i++) {
        sunrealtype p = x[i] * w[i];
        sum += p * p;
    }
    return sum;
}

static sunrealtype wrms_norm(N_Vector xv, N_Vector wv)
{
    return sqrt(wsqr_sum(xv, wv) / LEN(xv));
}

static sunrealtype vmin(N_Vector xv)
{
    sunindextype n = LEN(xv);
    const sunrealtype *x = DATA(xv);
    sunrealtype m = x[0];
    for (sunindextype i = 1; i < n; i++)
        if (x[i] < m)
            m = x[i];
    return m;
}

// z = sum c_i V_i; z may be V_0 (as in the serial version, not another)
static int lin_comb(int nv, sunrealtype *c, N_Vector *V, N_Vector zv)
{
    if (nv == 1) {
        scale(c[0], V[0], zv);
        return 0;
    }
    if (nv == 2) {
        lin_sum(c[0], V[0], c[1], V[1], zv);
        return 0;
    }
    sunindextype n = LEN(zv);
    sunrealtype *z = DATA(zv);
    if (V[0] == zv && c[0] == 1) {
        for (int k = 1; k < nv; k++) {
            const sunrealtype *x = DATA(V[k]);
            for (sunindextype i = 0; i < n; i++)
                z[i] += c[k] * x[i];
        }
        return 0;
    }
    if (V[0] == zv) {
        for (sunindextype i = 0; i < n; i++)
            z[i] *= c[0];
        for (int k = 1; k < nv; k++) {
            const sunrealtype *x = DATA(V[k]);
            for (sunindextype i = 0; i < n; i++)
                z[i] += c[k] * x[i];
        }
        return 0;
    }
    // the serial order: z = c_0 V_0, then z += c_k V_k for each k
    const sunrealtype *x0 = DATA(V[0]);
    for (sunindextype i = 0; i < n; i++)
        z[i] = c[0] * x0[i];
    for (int k = 1; k < nv; k++) {
        const sunrealtype *x = DATA(V[k]);
        for (sunindextype i = 0; i < n; i++)
            z[i] += c[k] * x[i];
    }
    return 0;
}

static int lin_sum_array(int nv, sunrealtype a, N_Vector *X, sunrealtype b,
                         N_Vector *Y, N_Vector *Z)
{
    for (int k = 0; k < nv; k++)
        lin_sum(a, X[k], b, Y[k], Z[k]);
    return 0;
}

void fm_nvec_lean(N_Vector v)
{
    N_VEnableFusedOps_Serial(v, SUNTRUE);
    N_Vector_Ops o = v->ops;
    o->nvlinearsum = lin_sum;
    o->nvconst = set_const;
    o->nvscale = scale;
    o->nvabs = vabs;
    o->nvinv = inv;
    o->nvwrmsnorm = wrms_norm;
    o->nvwsqrsumlocal = wsqr_sum;
    o->nvmin = vmin;
    o->nvminlocal = vmin;
    o->nvlinearcombination = lin_comb;
    o->nvlinearsumvectorarray = lin_sum_array;
}
