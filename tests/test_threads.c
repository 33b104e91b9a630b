/* test_threads.c: several threads at once, each loading a model with
 * libtcc, milling tests/data/jobs/straight.yaml from a shared checkpoint
 * and taking checkpoints of its own.  Every thread must get bit for bit
 * what one thread alone gets.  Built with -DFM_TSAN=ON, ThreadSanitizer
 * checks the locking of libtcc and the shared dexel blocks of the stock
 * copies (scripts/test.sh runs it so).  Threads record what they found;
 * only the main thread asserts (cmocka is not thread-safe). */
#include "fmtest.h"

#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job/job.h"

#define NTHREAD 3

// FNV-1a over the bits of doubles: equal hashes, equal runs
static void hash_add(uint64_t *h, const double *v, int n)
{
    const unsigned char *b = (const unsigned char *)v;
    for (size_t i = 0; i < n * sizeof *v; i++) {
        *h ^= b[i];
        *h *= 0x100000001b3ull;
    }
}

// what all threads share, read only while they run
typedef struct shared {
    const char *model;      /* resolved before the threads start */
    const fm_job *job;
    const fm_stock *stock;  /* the checkpoint half way */
    const fm_mill *mill;
    long from, split, to;   /* steps: resume, second checkpoint, end */
} shared;

// what one run of the second half gave
typedef struct result {
    uint64_t forces;        /* hash of every step's output */
    double volume;
} result;

typedef struct worker {
    const shared *sh;
    double mass[64];        /* M of the model at a fixed state */
    int nmass;
    result run, resumed;    /* from the shared checkpoint; from its own */
    char fail[1100];        /* empty, or what went wrong */
} worker;

// steps [from, to) of the job on m, hashed into *hash; finish: then
// remove what is still pending (the end of a run, not a checkpoint)
static int mill_steps(const fm_job *j, fm_mill *m, long from, long to,
                      int finish, uint64_t *hash)
{
    double dt = fm_job_dt(j);
    fm_path_cursor c;
    fm_path_cursor_init(&c, &j->path);
    for (long i = from; i < to; i++) {
        double x[3], pose[12];
        fm_mill_out o;
        fm_path_at(&c, i * dt, x);
        fm_job_pose(x, pose);
        if (fm_mill_step(m, pose, i * j->step, &o))
            return FM_FAIL;
        hash_add(hash, o.force, 3);
        hash_add(hash, o.moment, 3);
        hash_add(hash, &o.h_max, 1);
    }
    return finish ? fm_mill_finish(m) : FM_OK;
}

#define FNV0 0xcbf29ce484222325ull

// a model, then the second half of the job from the shared checkpoint,
// with a checkpoint of its own at split that runs to the end too
static void *work(void *arg)
{
    worker *w = arg;
    const shared *sh = w->sh;
    fm_error err = {0};
    // a model compiled by libtcc, while other threads compile theirs
    fm_load_opts opts = {FM_BACKEND_TCC, NULL, NULL};
    fm_model *mod = fm_model_load(sh->model, &opts, &err);
    fm_data *d = mod ? fm_data_new(mod, &err) : NULL;
    if (!d) {
        snprintf(w->fail, sizeof w->fail, "model: %s", err.msg);
        fm_model_free(mod);
        return NULL;
    }
    for (int i = 0; i < mod->ndof; i++) {
        d->q[i] = 0.1 * (i + 1);
        d->qd[i] = -0.2 * i;
    }
    const double *M = fm_data_eval(mod, d, 0, FM_MASS);
    w->nmass = mod->ndof * mod->ndof;
    memcpy(w->mass, M, sizeof(double) * (size_t)w->nmass);
    fm_data_free(d);
    fm_model_free(mod);

    // resume from the shared checkpoint: the copies share its dexel blocks
    // (and the other threads' copies do) until a cut writes into one
    fm_stock *s = fm_stock_copy(sh->stock), *cs = NULL;
    fm_mill *m = s ? fm_mill_copy(sh->mill, s, &err) : NULL, *cm = NULL;
    uint64_t h1 = FNV0, h2 = FNV0, h3 = FNV0;
    if (!m || mill_steps(sh->job, m, sh->from, sh->split, 0, &h1) ||
        !(cs = fm_stock_copy(s)) || !(cm = fm_mill_copy(m, cs, &err)) ||
        mill_steps(sh->job, m, sh->split, sh->to, 1, &h2)) {
        snprintf(w->fail, sizeof w->fail, "milling: %s",
                 err.msg[0] ? err.msg : "out of memory");
    } else {
        w->run.forces = h1 ^ (h2 * 31);
        w->run.volume = fm_stock_volume(s);
        // free the original first: the checkpoint must not depend on it
        fm_mill_free(m);
        fm_stock_free(s);
        m = NULL;
        s = NULL;
        if (mill_steps(sh->job, cm, sh->split, sh->to, 1, &h3))
            snprintf(w->fail, sizeof w->fail, "resumed: out of memory");
        w->resumed.forces = h1 ^ (h3 * 31); // the same steps, replayed
        w->resumed.volume = fm_stock_volume(cs);
    }
    fm_mill_free(m);
    fm_stock_free(s);
    fm_mill_free(cm);
    fm_stock_free(cs);
    return NULL;
}

static void test_threads(void **state)
{
    (void)state;
    fm_job j;
    fm_error err = {0};
    char model[4096];
    snprintf(model, sizeof model, "%s", fm_test_src("models/toolmass.yaml"));
    if (fm_job_load(&j, fm_test_src("tests/data/jobs/straight.yaml"), NULL,
                    &err))
        fail_msg("%s", err.msg);
    double dt = fm_job_dt(&j);
    long n = (long)floor(fm_path_duration(&j.path) / dt) + 1;
    // the checkpoint everybody resumes from: half way, inside the cut
    fm_stock *s0 = fm_stock_block(j.stock_lo, j.stock_hi, j.spacing, &err);
    assert_non_null(s0);
    fm_mill *m0 = fm_mill_new(&j.mill, s0, &err);
    assert_non_null(m0);
    uint64_t h0 = FNV0;
    long half = n / 2;
    assert_int_equal(mill_steps(&j, m0, 0, half, 0, &h0), FM_OK);
    shared sh = {model, &j, s0, m0, half, half + (n - half) / 2, n};

    // what one thread alone gets
    worker ref = {.sh = &sh};
    work(&ref);
    if (ref.fail[0])
        fail_msg("alone: %s", ref.fail);
    assert_true(ref.nmass > 0);
    assert_true(ref.run.volume < fm_stock_volume(s0));

    worker w[NTHREAD];
    pthread_t tid[NTHREAD];
    for (int i = 0; i < NTHREAD; i++) {
        memset(&w[i], 0, sizeof w[i]);
        w[i].sh = &sh;
        assert_int_equal(pthread_create(&tid[i], NULL, work, &w[i]), 0);
    }
    for (int i = 0; i < NTHREAD; i++)
        assert_int_equal(pthread_join(tid[i], NULL), 0);
    for (int i = 0; i < NTHREAD; i++) {
        if (w[i].fail[0])
            fail_msg("thread %d: %s", i, w[i].fail);
        assert_int_equal(w[i].nmass, ref.nmass);
        assert_memory_equal(w[i].mass, ref.mass,
                            sizeof(double) * (size_t)ref.nmass);
        assert_true(w[i].run.forces == ref.run.forces);
        assert_true(w[i].run.volume == ref.run.volume);
        assert_true(w[i].resumed.forces == ref.resumed.forces);
        assert_true(w[i].resumed.volume == ref.resumed.volume);
    }
    // a checkpoint continues exactly as its original
    assert_true(ref.resumed.forces == ref.run.forces);
    assert_true(ref.resumed.volume == ref.run.volume);
    // and the shared checkpoint is as it was: nobody wrote into it
    fm_stock *again = fm_stock_block(j.stock_lo, j.stock_hi, j.spacing, &err);
    fm_mill *ma = fm_mill_new(&j.mill, again, &err);
    uint64_t ha = FNV0;
    assert_int_equal(mill_steps(&j, ma, 0, half, 0, &ha), FM_OK);
    assert_true(ha == h0);
    assert_true(fm_stock_volume(again) == fm_stock_volume(s0));
    fm_stock_diff diff;
    assert_int_equal(fm_stock_compare(again, s0, &diff, NULL, &err), FM_OK);
    assert_true(diff.all.max_abs == 0 && diff.topo[0] + diff.topo[1] +
                                             diff.topo[2] == 0);
    print_message("%d threads, %ld steps each from step %ld: identical\n",
                  NTHREAD, n - half, half);
    fm_mill_free(ma);
    fm_stock_free(again);
    fm_mill_free(m0);
    fm_stock_free(s0);
    fm_job_free(&j);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
