/* test_oom.c: out of memory is an error, never a crash or an exit.
 *
 * The executable is linked with --wrap=malloc,calloc,realloc
 * (tests/CMakeLists.txt), so every allocation of flexmill's own code goes
 * through the wrappers below, which can make allocation number k fail.
 * Each case runs once to count its allocations, then again with each one
 * failing in turn (a sample of them for long cases): the call must then
 * return its failure code with "out of memory" in the message, or succeed
 * with the same result as without the failure. */
#include "fmtest.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "generator/emit.h"
#include "generator/topo.h"
#include "job/job.h"
#include "topo_build.h"

//---- the allocator ----

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);

static long counted;    /* allocations since arm() */
static long fail_at = -1; /* the one that fails, -1: none */

static int fails(void)
{
    return counted++ == fail_at;
}

void *__wrap_malloc(size_t n) { return fails() ? NULL : __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t size)
{
    return fails() ? NULL : __real_calloc(n, size);
}
void *__wrap_realloc(void *p, size_t n)
{
    return fails() ? NULL : __real_realloc(p, n);
}

static void arm(long k)
{
    counted = 0;
    fail_at = k;
}

// the failures to try among n allocations: all of the first 200, then
// about 300 spread over the rest
static long next_k(long k, long n)
{
    return k < 200 ? k + 1 : k + (n > 200 ? (n - 200) / 300 + 1 : 1);
}

//---- the generator ----

static void test_generate(void **state)
{
    (void)state;
    fm_topo t;
    fm_tb_chain(&t, 3, FM_TB_SKEW);
    fm_error err = {0};
    fm_code ref;
    arm(-1);
    assert_int_equal(fm_generate(&t, 0, NULL, &ref, &err), FM_OK);
    long n = counted;
    assert_true(n > 100);
    int failed = 0;
    for (long k = 0; k < n; k = next_k(k, n)) {
        fm_code c;
        fm_error e = {0};
        arm(k);
        int rc = fm_generate(&t, k % 2, NULL, &c, &e);
        arm(-1);
        if (rc == FM_OK) {
            if (k % 2 == 0)
                assert_string_equal(c.c_src, ref.c_src);
            fm_code_free(&c);
            continue;
        }
        failed++;
        assert_int_equal(rc, FM_FAIL);
        assert_int_equal(e.code, FM_FAIL);
        if (!strstr(e.msg, "out of memory"))
            fail_msg("allocation %ld of %ld: \"%s\"", k, n, e.msg);
        assert_null(c.c_src);
    }
    print_message("fm_generate: %ld allocations, %d failures reported\n", n,
                  failed);
    assert_true(failed > 0);
    fm_code_free(&ref);
    fm_topo_free(&t);
}

//---- milling ----

// a few hundred steps of the straight job on a copy of the stock, with
// checkpoints; FM_OK or the first failure
static int mill_some(const fm_job *j, const fm_stock *s0, double *vol,
                     fm_error *err)
{
    fm_stock *s = fm_stock_copy(s0), *c = NULL;
    fm_mill *m = s ? fm_mill_new(&j->mill, s, err) : NULL, *mc = NULL;
    int rc = m ? FM_OK : FM_FAIL;
    double dt = j->step / (j->rpm * 2 * 3.141592653589793 / 60);
    fm_path_cursor cur;
    fm_path_cursor_init(&cur, &j->path);
    for (long i = 6000; i < 6400 && rc == FM_OK; i++) {
        double x[3], pose[12];
        fm_mill_out o;
        fm_path_at(&cur, i * dt, x);
        fm_job_pose(x, pose);
        rc = fm_mill_step(m, pose, i * j->step, &o);
        if (i == 6200 && rc == FM_OK) {
            fm_stock_free(c);
            fm_mill_free(mc);
            mc = NULL;
            c = fm_stock_copy(s);
            mc = c ? fm_mill_copy(m, c, err) : NULL;
            rc = mc ? FM_OK : FM_FAIL;
        }
    }
    if (rc == FM_OK)
        rc = fm_mill_finish(m);
    *vol = rc == FM_OK ? fm_stock_volume(s) : 0;
    fm_mill_free(m);
    fm_mill_free(mc);
    fm_stock_free(s);
    fm_stock_free(c);
    return rc;
}

static void test_mill(void **state)
{
    (void)state;
    fm_job j;
    fm_error err = {0};
    arm(-1);
    if (fm_job_load(&j, fm_test_src("tests/data/jobs/straight.yaml"), NULL,
                    &err))
        fail_msg("%s", err.msg);
    fm_stock *s0 = fm_stock_block(j.stock_lo, j.stock_hi, j.spacing, &err);
    assert_non_null(s0);
    double vref;
    arm(-1);
    assert_int_equal(mill_some(&j, s0, &vref, &err), FM_OK);
    long n = counted;
    int failed = 0;
    for (long k = 0; k < n; k = next_k(k, n)) {
        fm_error e = {0};
        double v;
        arm(k);
        int rc = mill_some(&j, s0, &v, &e);
        arm(-1);
        if (rc == FM_OK) {
            assert_true(v == vref);
            continue;
        }
        failed++;
        assert_int_equal(rc, FM_FAIL);
    }
    print_message("milling: %ld allocations, %d failures reported\n", n,
                  failed);
    assert_true(failed > 0);
    fm_stock_free(s0);
    fm_job_free(&j);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_generate),
        cmocka_unit_test(test_mill),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
