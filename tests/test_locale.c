/* test_locale.c: numbers are read and written with '.' whatever the
 * program's locale.  A host program may call setlocale(LC_ALL, ""): under
 * LC_NUMERIC=de_DE.UTF-8 printf writes 1,5 and strtod stops at the '.' of
 * 1.5.  Everything flexmill reads (YAML, G-code) and writes (generated C,
 * JSON, CSV), and the C that libtcc compiles, must not notice.
 * scripts/setup.sh generates the locale; a machine without it fails here
 * rather than skipping. */
#include "fmtest.h"

#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "base/out.h"
#include "generator/emit.h"
#include "generator/topo.h"
#include "job/job.h"
#include "load/load.h"

//---- what is computed under one locale ----

typedef struct outputs {
    fm_code code;       /* generated C of toolmass */
    double mass[16];    /* its M, compiled by libtcc, at a fixed state */
    fm_path path;       /* a G-code program with decimals */
    double spacing;     /* a number of a job's YAML */
    char json[256];
} outputs;

static void compute(outputs *o)
{
    fm_error err = {0};
    FILE *f;
    fm_topo t;
    if (fm_topo_read_yaml(fm_test_src("models/toolmass.yaml"), &t, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(fm_generate(&t, 0, NULL, &o->code, &err), FM_OK);
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, NULL};
    fm_model *m = fm_model_build(&t, &opts, NULL, &err);
    if (!m)
        fail_msg("%s", err.msg);
    fm_data *d = fm_data_new(m, &err);
    assert_non_null(d);
    for (int i = 0; i < m->ndof; i++)
        d->q[i] = 0.25 * (i + 1);
    memcpy(o->mass, fm_data_eval(m, d, 0, FM_MASS),
           sizeof(double) * (size_t)(m->ndof * m->ndof));
    fm_data_free(d);
    fm_model_free(m);
    fm_topo_free(&t);

    fm_job j;
    if (fm_job_load(&j, fm_test_src("tests/data/jobs/straight.yaml"), NULL,
                    &err))
        fail_msg("%s", err.msg);
    o->spacing = j.spacing;
    fm_job_free(&j);
    char nc[600];
    snprintf(nc, sizeof nc, "%s/p.nc", fm_test_tmpdir());
    f = fopen(nc, "w");
    assert_non_null(f);
    fputs("G21 G90\nS11250 M3\nG0 X1.5 Y-2.25 Z0.125\nG1 Y36.5 F2925.5\n"
          "G1 X-0.75 Y.5\nM5\n", f);
    fclose(f);
    fm_gcode_ctx ctx = {11250, -1, 0.01, 0.1};
    assert_int_equal(fm_gcode_load(&o->path, nc, &ctx, &err), FM_OK);

    f = fmemopen(o->json, sizeof o->json, "w");
    assert_non_null(f);
    fm_json js;
    fm_json_init(&js, f);
    fm_json_obj(&js, NULL);
    fm_json_num(&js, "x", 1.5);
    fm_json_nums(&js, "v", (const double[]){-0.25, 3e-7}, 2);
    fm_json_end_obj(&js);
    fm_json_done(&js);
    fclose(f);
}

static void release(outputs *o)
{
    fm_code_free(&o->code);
    fm_path_free(&o->path);
}

static void test_decimal_comma(void **state)
{
    (void)state;
    outputs c, de;
    memset(&c, 0, sizeof c);
    memset(&de, 0, sizeof de);
    compute(&c);
    assert_non_null(strstr(c.json, "1.5"));
    assert_close(c.spacing, 1e-4, 1e-12, 0);

    if (!setlocale(LC_NUMERIC, "de_DE.UTF-8"))
        fail_msg("no de_DE.UTF-8 locale: run scripts/setup.sh");
    char probe[16];
    snprintf(probe, sizeof probe, "%g", 1.5);
    assert_string_equal(probe, "1,5"); // the locale is in force
    compute(&de);
    snprintf(probe, sizeof probe, "%g", 1.5);
    assert_string_equal(probe, "1,5"); // and flexmill left it so
    char buf[FM_FMT_DOUBLE_SIZE];
    int direct = fm_strtod("1.5", NULL) == 1.5 &&
                 !strcmp(fm_fmt_double(buf, 0.1), "0.1");
    setlocale(LC_NUMERIC, "C");

    assert_string_equal(de.code.c_src, c.code.c_src);
    assert_string_equal(de.code.h_src, c.code.h_src);
    assert_memory_equal(de.mass, c.mass, sizeof c.mass);
    assert_true(de.spacing == c.spacing);
    assert_int_equal(de.path.n, 3);
    assert_int_equal(de.path.n, c.path.n);
    for (int i = 0; i < c.path.n; i++) {
        assert_memory_equal(de.path.move[i].to, c.path.move[i].to,
                            sizeof c.path.move[i].to);
        assert_true(de.path.move[i].speed == c.path.move[i].speed);
    }
    assert_close(c.path.move[0].to[1], -2.25e-3, 1e-15, 0);
    assert_close(c.path.move[2].to[0], -0.75e-3, 1e-15, 0);
    assert_string_equal(de.json, c.json);
    assert_true(direct);
    release(&c);
    release(&de);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_decimal_comma),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
