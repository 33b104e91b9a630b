/* stock_compare.c: eq. 11's comparison of a simulated workpiece with the
 * ideal one, ray by ray.
 *
 * Where both rays hold the same number of intervals their ends pair in
 * order.  An interval start faces -axis (material lies beyond it), an end
 * faces +axis; the deviation is positive where the actual boundary lies
 * outside the ideal one, i.e. material was left:
 *     start: d = s_ideal - s_actual,   end: d = s_actual - s_ideal.
 * Where the counts differ (a wall cut through, a ridge left standing) no
 * pairing is meaningful: the ray is counted in topo[] and adds the length
 * of the symmetric difference of the two material sets to sum_abs, which is
 * what sum |d| is when the counts agree, so eq. 11 stays continuous.
 */
#include "base/num.h"
#include "base/stats.h"
#include "mill/stock_impl.h"

#include <math.h>
#include <string.h>

/* the statistics of one face's deviations */
static void acc_done(const fm_acc *a, fm_face_err *e)
{
    e->n = (int)a->n;
    e->max_abs = a->max_abs;
    e->rms = fm_acc_rms(a);
    e->mean = fm_acc_mean(a);
}

/* length of the material in exactly one of the two rays */
static double sym_diff(const fm_ray *p, const fm_ray *q)
{
    const double *a = fm_ray_cv(p), *b = fm_ray_cv(q);
    int na = 2 * p->n, nb = 2 * q->n, i = 0, j = 0;
    int ina = 0, inb = 0;
    double len = 0, last = 0;
    // sweep the merged boundary points; the xor of the two states holds
    // between consecutive points
    while (i < na || j < nb) {
        double x;
        int from_a = j >= nb || (i < na && a[i] <= b[j]);
        x = from_a ? a[i] : b[j];
        if (ina != inb)
            len += x - last;
        if (from_a)
            ina = !ina, i++;
        else
            inb = !inb, j++;
        last = x;
    }
    return len;
}

/* eq. 11 ray by ray: pair the ends, or count the ray as a topology change */
int fm_stock_compare(const fm_stock *actual, const fm_stock *ideal,
                     fm_stock_diff *diff, FILE *csv, fm_error *err)
{
    return fm_stock_compare_csv(actual, ideal, diff, csv, -1, NULL, err);
}

/* the same, the CSV holding only the ends moved by more than csv_min */
int fm_stock_compare_csv(const fm_stock *actual, const fm_stock *ideal,
                         fm_stock_diff *diff, FILE *csv, double csv_min,
                         long *rows, fm_error *err)
{
    memset(diff, 0, sizeof *diff);
    long nrow = 0;
    if (rows)
        *rows = 0;
    for (int a = 0; a < 3; a++) {
        if (actual->n[a] != ideal->n[a] ||
            fabs(actual->lo[a] - ideal->lo[a]) > FM_STOCK_EPS ||
            fabs(actual->d[a] - ideal->d[a]) > FM_STOCK_EPS) {
            fm_error_set(err, FM_BADINPUT,
                         "stock compare: the two workpieces have different "
                         "grids along %c (%d cells from %g by %g, %d from %g "
                         "by %g)",
                         "xyz"[a], actual->n[a], actual->lo[a], actual->d[a],
                         ideal->n[a], ideal->lo[a], ideal->d[a]);
            return FM_BADINPUT;
        }
    }
    fm_acc face[6], all;
    memset(face, 0, sizeof face);
    memset(&all, 0, sizeof all);
    for (int a = 0; a < 3; a++) {
        const fm_family *fa = &actual->fam[a], *fi = &ideal->fam[a];
        double sum_abs = 0;
        for (int iv = 0; iv < fa->nv; iv++) {
            for (int iu = 0; iu < fa->nu; iu++) {
                size_t k = (size_t)iu + (size_t)fa->nu * (size_t)iv;
                const fm_ray *ra = fm_fam_ray(fa, k), *ri = fm_fam_ray(fi, k);
                if (ra->n != ri->n) {
                    diff->topo[a]++;
                    sum_abs += sym_diff(ra, ri);
                    continue;
                }
                const double *va = fm_ray_cv(ra), *vi = fm_ray_cv(ri);
                for (int m = 0; m < 2 * ra->n; m++) {
                    int end = m & 1;
                    double d = end ? va[m] - vi[m] : vi[m] - va[m];
                    fm_acc_add(&face[2 * a + end], d);
                    fm_acc_add(&all, d);
                    sum_abs += fabs(d);
                    if (csv && (csv_min < 0 || fabs(d) > csv_min)) {
                        locale_t loc = fm_locale_c();
                        fprintf(csv, "%c,%d,%d,%.17g,%.17g,%.17g\n",
                                "xyz"[a], iu, iv, vi[m], va[m], d);
                        fm_locale_restore(loc);
                        nrow++;
                    }
                }
            }
        }
        diff->sum_abs[a] = sum_abs;
    }
    for (int k = 0; k < 6; k++)
        acc_done(&face[k], &diff->face[k]);
    acc_done(&all, &diff->all);
    if (rows)
        *rows = nrow;
    if (csv && ferror(csv)) {
        fm_error_set(err, FM_FAIL, "stock compare: writing the CSV failed");
        return FM_FAIL;
    }
    return FM_OK;
}
