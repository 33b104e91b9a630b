/* test_ckpt.c: checkpoints of the coupled simulation (sim/, issue 8).
 *
 * The compensation's finite differences restart perturbed runs from
 * checkpoints of the nominal one (fm_sim_clone at an IDA restart,
 * fm_simrun_resume).  Checked on two jobs, the prescribed tool mass
 * (tests/data/jobs/comp_toolmass_short.yaml) and the planar 2R arm under
 * computed torque (jobs/planar2r-face.yaml, shortened):
 *  - a run resumed from a checkpoint with the same nodes reproduces the
 *    full run's TCP error at every later step to 1e-12 m;
 *  - with a node after the checkpoint moved by 10 um, the resumed run
 *    reproduces the full run of the moved nodes to 1e-12 m (so the
 *    checkpoint holds the whole state: integrator, controller, inverse
 *    kinematics warm start, chip memory, workpiece);
 *  - restarting IDA changes the result by no more than the integrator's
 *    tolerance (printed, and bounded);
 *  - a checkpoint asked for away from a restart is refused.
 */
#include "fmtest.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sim/simjob.h"

/* the error of every step, by index */
typedef struct trace {
    long n;
    double *dev; /* 3 per step */
} trace;

static void rec_step(void *ctx, const fm_simrun *r, const fm_simrun_step *st)
{
    (void)r;
    trace *tr = ctx;
    if (st->k >= 0 && st->k < tr->n)
        memcpy(tr->dev + 3 * st->k, st->dev, sizeof st->dev);
}

static void trace_init(trace *t, long n)
{
    t->n = n;
    t->dev = calloc(3 * n, sizeof *t->dev);
    assert_non_null(t->dev);
    for (long i = 0; i < 3 * n; i++)
        t->dev[i] = NAN;
}

// max |a - b| over steps k0..n-1 (NaN where a step is missing)
static double trace_diff(const trace *a, const trace *b, long k0)
{
    double d = 0;
    for (long i = 3 * k0; i < 3 * a->n; i++) {
        double e = fabs(a->dev[i] - b->dev[i]);
        if (!(e <= d))
            d = isnan(e) ? NAN : e;
        if (isnan(d))
            return d;
    }
    return d;
}

typedef struct job {
    fm_simjob sj;
    fm_model *m;
    long nsteps;
} job;

// y_end, step, atol_v: 0 for the job's own
static void job_load(job *j, const char *path, double y_end, double step,
                     double atol_v)
{
    fm_error err = {0};
    if (fm_simjob_load(&j->sj, fm_test_src(path), &err))
        fail_msg("%s", err.msg);
    // shortened: from 8 mm before the block (3 mm before the tool
    // touches it) to y_end
    if (y_end != 0) {
        j->sj.job.path.start[1] = -8e-3;
        j->sj.job.path.move[0].to[1] = y_end;
    }
    if (step != 0)
        j->sj.job.step = step * M_PI / 180;
    if (atol_v != 0)
        j->sj.atol_v = atol_v;
    j->m = fm_model_load(j->sj.model_file,
                         &(fm_load_opts){FM_BACKEND_TCC, NULL, 0}, &err);
    if (!j->m)
        fail_msg("%s", err.msg);
}

static void job_free(job *j)
{
    fm_model_free(j->m);
    fm_simjob_free(&j->sj);
}

// a full run of nodes (NULL: the job's) with restarts every R steps and a
// checkpoint at step kc (0: none), traced into *t (sized here)
static void run_full(job *j, const fm_traj *nodes, long R, long kc,
                     fm_simrun *r, trace *t)
{
    fm_error err = {0};
    if (fm_simrun_init(r, &j->sj, j->m, nodes, &err))
        fail_msg("%s", err.msg);
    double dt = fm_job_dt(&j->sj.job);
    j->nsteps = (long)ceil((r->t_end - r->traj.node[0].t) / dt - 1e-9) + 1;
    trace_init(t, j->nsteps);
    r->restart_every = R;
    r->ckpt_at = kc > 0 ? &kc : NULL;
    r->nckpt_at = kc > 0 ? 1 : 0;
    if (fm_simrun_run(r, rec_step, t, NULL, &err))
        fail_msg("%s", err.msg);
    r->ckpt_at = NULL; // kc is local: the count alone is kept for freeing
}

// the first node after time t whose neighbour before is after t too
static int node_after(const fm_traj *tr, double t)
{
    for (int i = 1; i + 1 < tr->n; i++)
        if (tr->node[i - 1].t > t)
            return i;
    return -1;
}

static void check_job(const char *path, double y_end, double step,
                      double atol_v, long R, long kc)
{
    job j = {0};
    job_load(&j, path, y_end, step, atol_v);
    fm_error err = {0};

    // the job's nodes and one more on the curve at 60% of the pass, so
    // that a node lies well after the checkpoint
    fm_simrun r0;
    fm_traj base = {0};
    if (fm_simrun_init(&r0, &j.sj, j.m, NULL, &err) ||
        fm_traj_copy(&base, &r0.traj, &err) ||
        fm_traj_insert(&base, base.node[0].t + 0.6 * (r0.t_end -
                                                      base.node[0].t),
                       NULL, &err))
        fail_msg("%s", err.msg);
    fm_simrun_free(&r0);

    // nominal, with the checkpoint; then resumed with the same nodes
    fm_simrun nom;
    trace tn, tr;
    run_full(&j, &base, R, kc, &nom, &tn);
    assert_non_null(nom.ckpt);
    assert_non_null(nom.ckpt[0]);
    assert_int_equal(fm_sim_steps(nom.ckpt[0]), kc);
    fm_simrun res;
    assert_int_equal(fm_simrun_init_like(&res, &nom, &nom.traj, &err), FM_OK);
    trace_init(&tr, j.nsteps);
    assert_int_equal(fm_simrun_resume(&res, nom.ckpt[0], rec_step, &tr, &err),
                     FM_OK);
    double d_same = trace_diff(&tn, &tr, kc);
    print_message("%s: resumed at step %ld of %ld, same nodes: max "
                  "difference %.3g m\n", path, kc, j.nsteps, d_same);
    assert_true(d_same <= 1e-12);
    fm_simrun_free(&res);

    // a node after the checkpoint moved by 10 um in x and y: full run of
    // the moved nodes against the resumed one
    double t_ck = nom.traj.node[0].t + kc * fm_job_dt(&j.sj.job);
    int i = node_after(&nom.traj, t_ck);
    assert_true(i > 0);
    fm_traj moved = {0};
    assert_int_equal(fm_traj_copy(&moved, &nom.traj, &err), FM_OK);
    fm_traj_node nd = moved.node[i];
    nd.p[0] += 10e-6, nd.p[1] += 10e-6;
    assert_int_equal(fm_traj_set_node(&moved, i, &nd, &err), FM_OK);
    fm_simrun full;
    trace tf, tm;
    run_full(&j, &moved, R, 0, &full, &tf);
    assert_int_equal(fm_simrun_init_like(&res, &nom, &moved, &err), FM_OK);
    trace_init(&tm, j.nsteps);
    assert_int_equal(fm_simrun_resume(&res, nom.ckpt[0], rec_step, &tm, &err),
                     FM_OK);
    double d_moved = trace_diff(&tf, &tm, kc);
    double d_effect = trace_diff(&tf, &tn, kc);
    print_message("%s: node %d (t = %.4f s) moved by 10 um: the error "
                  "changes by up to %.3g m; resumed against full: %.3g m\n",
                  path, i, nom.traj.node[i].t, d_effect, d_moved);
    assert_true(d_effect > 1e-7); // the move is seen
    assert_true(d_moved <= 1e-12);
    fm_simrun_free(&res);
    fm_simrun_free(&full);

    // restarts against none: within the integrator's tolerance
    fm_simrun plain;
    trace tp;
    run_full(&j, &base, 0, 0, &plain, &tp);
    double d_restart = trace_diff(&tn, &tp, 0);
    print_message("%s: restarting IDA every %ld steps moves the error by "
                  "up to %.3g m\n", path, R, d_restart);
    assert_true(d_restart < 1e-6);
    fm_simrun_free(&plain);

    fm_traj_free(&moved);
    fm_traj_free(&base);
    fm_simrun_free(&nom);
    free(tn.dev), free(tr.dev), free(tf.dev), free(tm.dev), free(tp.dev);
    job_free(&j);
}

// scripts/valgrind.sh sets FM_VALGRIND: coarser steps there, the same
// checks (a third of the steps)
static double step_deg(double deg)
{
    return getenv("FM_VALGRIND") ? 3 * deg : deg;
}

static void test_toolmass(void **state)
{
    (void)state;
    check_job("tests/data/jobs/comp_toolmass_short.yaml", 0, step_deg(4), 0,
              500, getenv("FM_VALGRIND") ? 1000 : 4000);
}

static void test_planar(void **state)
{
    (void)state;
    // computed torque: the controller and the IK are in the checkpoint.
    // atol_v 1e-7, not the job's 1e-5: a restart's effect follows the
    // velocity tolerance, not rtol (measured: 3e-8 m at 1e-8, 1.5e-7 m at
    // 1e-7, 7e-7 to 1e-6 m at 1e-6, the same for rtol 1e-5 to 1e-8), and
    // at 1e-6 it reached the 1e-6 m bound at valgrind's 12 deg steps
    check_job("jobs/planar2r-face.yaml", 10e-3, step_deg(4), 1e-7, 500,
              getenv("FM_VALGRIND") ? 1000 : 3000);
}

// a checkpoint away from a restart is refused, with a message
static void test_not_at_restart(void **state)
{
    (void)state;
    job j = {0};
    job_load(&j, "tests/data/jobs/comp_toolmass_short.yaml", -4e-3, 0, 0);
    fm_error err = {0};
    fm_simrun r;
    if (fm_simrun_init(&r, &j.sj, j.m, NULL, &err))
        fail_msg("%s", err.msg);
    long kc = 7;
    r.restart_every = 5;
    r.ckpt_at = &kc;
    r.nckpt_at = 1;
    assert_int_equal(fm_simrun_run(&r, NULL, NULL, NULL, &err), FM_FAIL);
    assert_non_null(strstr(err.msg, "checkpoint must be taken at a restart"));
    r.ckpt_at = NULL;
    fm_simrun_free(&r);
    job_free(&j);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_toolmass),
        cmocka_unit_test(test_planar),
        cmocka_unit_test(test_not_at_restart),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
