/* consumer.c: a program outside flexmill, built against the installed
 * library only (tests/cli/install.sh builds it through pkg-config and
 * through find_package).  Loads a model, evaluates the flexible M at the
 * state given on the command line, and prints M row by row and one
 * parameter's default, for the test to compare with `flexmill eval`.
 *
 *   consumer MODEL.yaml Q1,Q2,...
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "flexmill.h"

// "1.5,-2,3e-3" into q (n values exactly); 0 or -1
static int parse_q(const char *s, double *q, int n)
{
    for (int i = 0; i < n; i++) {
        char *end;
        q[i] = strtod(s, &end);
        if (end == s || (*end != (i + 1 < n ? ',' : '\0')))
            return -1;
        s = end + 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: consumer MODEL.yaml Q1,Q2,...\n");
        return 2;
    }
    fm_error err = {0};
    fm_model *m = fm_model_load(argv[1], NULL, &err);
    if (!m) {
        fprintf(stderr, "consumer: %s\n", err.msg);
        return 1;
    }
    fm_data *d = fm_data_new(m, &err);
    if (!d || parse_q(argv[2], d->q, m->ndof)) {
        fprintf(stderr, "consumer: %s\n", d ? "need ndof values of q" : err.msg);
        fm_data_free(d);
        fm_model_free(m);
        return 2;
    }
    const double *M = fm_data_eval(m, d, 0, FM_MASS);
    printf("model %s ndof %d\n", m->name, m->ndof);
    int k = fm_model_param(m, "spindle_mass");
    printf("spindle_mass %.17g\n", k >= 0 ? m->param_default[k] : -1.0);
    for (int i = 0; i < m->ndof; i++)
        for (int j = 0; j < m->ndof; j++)
            printf("%.17g%c", M[i * m->ndof + j], j + 1 < m->ndof ? ' ' : '\n');
    fm_data_free(d);
    fm_model_free(m);
    return 0;
}
