/* test_mill.c: whole runs with an ideally stiff machine: removed volume,
 * a path offset seen on the right face, entry and exit ramps, and the
 * independence of the result from the removal interval */
#include "fmtest.h"
#include "millrun/millrun.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "job/job.h"

// |F| per step, collected by the run callback
typedef struct trace {
    double *f;
    long n, cap;
} trace;

static void collect(void *ctx, double t, double phi, const fm_mill_out *o)
{
    (void)t;
    (void)phi;
    trace *tr = ctx;
    if (tr->n == tr->cap) {
        tr->cap = tr->cap ? 2 * tr->cap : 4096;
        tr->f = realloc(tr->f, sizeof *tr->f * (size_t)tr->cap);
        assert_non_null(tr->f);
    }
    tr->f[tr->n++] = sqrt(o->force[0] * o->force[0] +
                          o->force[1] * o->force[1] +
                          o->force[2] * o->force[2]);
}

static void load(fm_job *j, const char *rel)
{
    fm_error err = {0};
    if (fm_job_load(j, fm_test_src(rel), NULL, &err))
        fail_msg("%s", err.msg);
}

static void run(const fm_job *j, fm_run *r, trace *tr)
{
    fm_error err = {0};
    if (fm_job_run(j, r, tr ? collect : NULL, tr, 0, &err))
        fail_msg("%s", err.msg);
}

//---- volume ----

static void test_removed_volume(void **state)
{
    (void)state;
    fm_job j;
    fm_run r;
    load(&j, "tests/data/jobs/straight.yaml");
    run(&j, &r, NULL);
    // a_p a_e L = 2 * 5 * 30 mm^3
    assert_close(r.expected, 2e-3 * 5e-3 * 30e-3, 1e-12, 0);
    print_message("removed %.6g mm^3, ideal %.6g, a_p a_e L %.6g\n",
                  r.vol_removed * 1e9, r.vol_ideal_removed * 1e9,
                  r.expected * 1e9);
    // the acceptance bound is 0.5%; the sweeps are exact for a straight
    // pass (z rays exact, x/y rays on the lattice), so hold them to 1e-6
    // to catch any regression long before it matters
    assert_close(r.vol_removed, r.expected, 1e-6, 0);
    assert_close(r.vol_ideal_removed, r.expected, 1e-6, 0);
    // the machined part is the ideal one: no surface error
    fm_stock_diff d;
    fm_error err = {0};
    assert_int_equal(fm_stock_compare(r.stock, r.ideal, &d, NULL, &err), 0);
    assert_true(d.all.max_abs < 1e-6);
    fm_run_free(&r);
    fm_job_free(&j);
}

//---- offset ----

static void test_offset_moves_wall(void **state)
{
    (void)state;
    fm_job j;
    fm_run r;
    load(&j, "tests/data/jobs/straight.yaml");
    // the tool centre 0.1 mm towards the material: the wall x = 5 mm
    // (the stock's -x facing surface) moves to 5.1 mm: overcut there
    const double delta = 0.1e-3;
    j.offset[0] = delta;
    run(&j, &r, NULL);
    fm_stock_diff d;
    fm_error err = {0};
    char path[1024];
    snprintf(path, sizeof path, "%s/dev.csv", fm_test_tmpdir());
    FILE *f = fopen(path, "w+");
    assert_non_null(f);
    assert_int_equal(fm_stock_compare(r.stock, r.ideal, &d, f, &err), 0);
    print_message("face -x: %d points, mean %.4g mm, max |d| %.4g mm; "
                  "floor +z mean %.3g mm\n", d.face[0].n,
                  d.face[0].mean * 1e3, d.face[0].max_abs * 1e3,
                  d.face[5].mean * 1e3);
    // the face summaries mix the moved wall with untouched block faces of
    // the same orientation: the x-rays through the cut (a_p of the 5 mm
    // high block) each see -delta, the others 0
    assert_close(d.face[0].max_abs, delta, 1e-6, 0);
    assert_close(d.face[0].mean, -delta * 2.0 / 5.0, 1e-6, 0);
    assert_true(d.face[1].max_abs < 1e-9 && d.face[2].max_abs < 1e-9 &&
                d.face[3].max_abs < 1e-9 && d.face[4].max_abs < 1e-9);
    // per boundary point: every x-ray in the cut ends delta further at
    // x = 5 mm; the only z-rays that changed are the column between the
    // two walls (x cell 50), whose top went down by a_p
    rewind(f);
    char line[256];
    long nx = 0, nz = 0, other = 0;
    while (fgets(line, sizeof line, f)) {
        char axis;
        int i, jj;
        double si, sa, dev;
        assert_int_equal(sscanf(line, "%c,%d,%d,%lf,%lf,%lf", &axis, &i,
                                &jj, &si, &sa, &dev), 6);
        if (fabs(dev) < 1e-12)
            continue;
        if (axis == 'x' && fabs(si - 5e-3) < 1e-9 && fabs(dev + delta) < 1e-9)
            nx++;
        else if (axis == 'z' && i == 50 && fabs(si) < 1e-12 &&
                 fabs(dev + 2e-3) < 1e-9) /* x cell 50: 5 to 5.1 mm */
            nz++;
        else
            other++;
    }
    fclose(f);
    print_message("%ld x-rays moved by -delta, %ld z-rays by -a_p, %ld "
                  "others\n", nx, nz, other);
    assert_int_equal(nx, 300 * 20); /* y cells x cut-depth cells */
    assert_int_equal(nz, 300);
    assert_int_equal(other, 0);
    // and the extra volume is the slab a_p delta L
    assert_close(r.vol_removed - r.vol_ideal_removed, 2e-3 * delta * 30e-3,
                 0.01, 0);
    fm_run_free(&r);
    fm_job_free(&j);
}

//---- entry and exit ----

// the force ramps up over the engagement length and down at the exit,
// without spikes: the per-revolution maximum grows (shrinks) and never
// exceeds the steady maximum by more than 2%
static void test_entry_exit(void **state)
{
    (void)state;
    fm_job j;
    fm_run r;
    trace tr = {0};
    load(&j, "tests/data/jobs/straight.yaml");
    run(&j, &r, &tr);
    int per_rev = (int)lround(2 * M_PI / j.step);
    long revs = tr.n / per_rev;
    double *env = calloc((size_t)revs, sizeof *env);
    for (long i = 0; i < revs * per_rev; i++)
        env[i / per_rev] = fmax(env[i / per_rev], tr.f[i]);
    // travel per revolution and the tool centre y at each revolution
    double adv = j.feed_per_tooth * j.mill.tool.teeth, y0 = j.path.start[1];
    double R = j.mill.tool.diameter / 2;
    // steady: centre y in [R + 1, L - R - 1] mm (the whole arc in the block)
    double steady = 0;
    long first = -1, last = -1;
    for (long k = 0; k < revs; k++) {
        double y = y0 + (k + 0.5) * adv;
        if (y > 1e-3 && y < 30e-3 - R - 1e-3)
            steady = fmax(steady, env[k]);
        if (env[k] > 0 && first < 0)
            first = k;
        if (env[k] > 0)
            last = k;
    }
    // first contact when the tool front reaches the block (c = -R), last
    // when the wall point leaves it (c = L)
    double y_first = y0 + first * adv, y_last = y0 + (last + 1) * adv;
    print_message("first cut at y = %.3f mm, last at %.3f mm, steady max "
                  "%.2f N\n", y_first * 1e3, y_last * 1e3, steady);
    assert_true(fabs(y_first + R) <= 2 * adv);
    assert_true(fabs(y_last - 30e-3) <= 2 * adv);
    double top = 0;
    for (long i = 0; i < tr.n; i++)
        top = fmax(top, tr.f[i]);
    assert_true(top <= 1.02 * steady);
    // the engaged arc spans y in [c, c + R]: entry while the centre c goes
    // from -R to 0, exit from L - R to L
    for (long k = first + 1; k < revs; k++) {
        double y = y0 + (k + 0.5) * adv;
        if (y < -adv)
            assert_true(env[k] >= env[k - 1] - 0.005 * steady);
        if (y > 30e-3 - R + adv)
            assert_true(env[k] <= env[k - 1] + 0.005 * steady);
    }
    free(env);
    free(tr.f);
    fm_run_free(&r);
    fm_job_free(&j);
}

//---- removal interval ----

// the chip memory carries the regeneration and the stock only bounds the
// material, so updating the stock every 4 steps or every 2 revolutions
// gives the same forces and the same workpiece
static void test_removal_interval(void **state)
{
    (void)state;
    fm_job j;
    fm_run r[2];
    trace tr[2] = {{0}, {0}};
    int every[2] = {4, 360};
    for (int k = 0; k < 2; k++) {
        load(&j, "tests/data/jobs/straight.yaml");
        j.mill.removal_every = every[k];
        // a 12 mm long block keeps the frequent-removal run short
        j.stock_hi[1] = 12e-3;
        j.path.move[0].to[1] = 18e-3;
        run(&j, &r[k], &tr[k]);
        fm_job_free(&j);
    }
    assert_int_equal(tr[0].n, tr[1].n);
    double peak = 0, worst = 0;
    for (long i = 0; i < tr[0].n; i++) {
        peak = fmax(peak, tr[0].f[i]);
        worst = fmax(worst, fabs(tr[0].f[i] - tr[1].f[i]));
    }
    print_message("removal every 4 vs 360 steps: worst |dF| %.3g N of %.1f "
                  "N\n", worst, peak);
    assert_true(peak > 100);
    assert_true(worst <= 1e-9 * peak);
    assert_close(r[0].vol_removed, r[1].vol_removed, 1e-9, 0);
    for (int k = 0; k < 2; k++) {
        free(tr[k].f);
        fm_run_free(&r[k]);
    }
}

//---- checkpoints ----

// a copy of the state (and of its stock) mid-cut continues exactly as the
// original: what the compensation needs to restart a pass near the entry
static void test_checkpoint(void **state)
{
    (void)state;
    fm_job j;
    fm_error err = {0};
    load(&j, "tests/data/jobs/straight.yaml");
    fm_stock *s0 = fm_stock_block(j.stock_lo, j.stock_hi, j.spacing, &err);
    assert_non_null(s0);
    fm_mill *m0 = fm_mill_new(&j.mill, s0, &err), *m1 = NULL;
    assert_non_null(m0);
    fm_stock *s1 = NULL;
    double dt = fm_job_dt(&j);
    fm_path_cursor c0, c1;
    fm_path_cursor_init(&c0, &j.path);
    long n = 9000, split = 6000; /* the split is in the cut, y = 2.7 mm */
    double worst = 0, peak = 0;
    for (long i = 0; i < n; i++) {
        if (i == split) {
            s1 = fm_stock_copy(s0);
            assert_non_null(s1);
            m1 = fm_mill_copy(m0, s1, &err);
            assert_non_null(m1);
            c1 = c0;
        }
        double x[3], pose[12];
        fm_mill_out o0, o1;
        fm_path_at(&c0, i * dt, x);
        fm_job_pose(x, pose);
        fm_mill_step(m0, pose, i * j.step, &o0);
        if (!m1)
            continue;
        fm_path_at(&c1, i * dt, x);
        fm_job_pose(x, pose);
        fm_mill_step(m1, pose, i * j.step, &o1);
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(o0.force[k] - o1.force[k]));
        peak = fmax(peak, fabs(o0.force[0]));
    }
    fm_mill_finish(m0);
    fm_mill_finish(m1);
    print_message("checkpoint: worst |dF| %.3g N (peak Fx %.1f N)\n", worst,
                  peak);
    assert_true(peak > 100);
    assert_true(worst == 0);
    assert_true(fm_stock_volume(s0) == fm_stock_volume(s1));
    fm_mill_free(m0);
    fm_mill_free(m1);
    fm_stock_free(s0);
    fm_stock_free(s1);
    fm_job_free(&j);
}

//---- G-code and inline paths agree ----

static void test_gcode_same_as_inline(void **state)
{
    (void)state;
    fm_job a, b;
    load(&a, "tests/data/jobs/straight.yaml");
    load(&b, "tests/data/jobs/straight-gcode.yaml");
    // the G-code program starts above, goes down in a rapid, cuts, leaves
    assert_int_equal(b.path.n, 3);
    assert_true(b.path.move[0].rapid && !b.path.move[1].rapid);
    assert_close(b.path.move[1].speed, a.path.move[0].speed, 1e-12, 0);
    for (int k = 0; k < 3; k++)
        assert_close(b.path.move[1].to[k], a.path.move[0].to[k], 1e-12,
                     1e-9);
    fm_job_free(&a);
    fm_job_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_removed_volume),
        cmocka_unit_test(test_offset_moves_wall),
        cmocka_unit_test(test_entry_exit),
        cmocka_unit_test(test_removal_interval),
        cmocka_unit_test(test_checkpoint),
        cmocka_unit_test(test_gcode_same_as_inline),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
