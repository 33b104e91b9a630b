/* test_job.c: job, material and G-code readers: values, units, and the
 * exact file:line:col of every kind of bad input */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "job/job.h"

//---- helpers ----

// write text to DIR/name, one directory for the whole run (a job and its
// material side by side); returns the path (static buffer per slot)
static const char *put(const char *name, const char *text)
{
    static char dir[1024], buf[4][1200];
    static int slot;
    if (!dir[0])
        snprintf(dir, sizeof dir, "%s", fm_test_tmpdir());
    char *p = buf[slot++ % 4];
    snprintf(p, 1200, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

// the error message must be exactly "PATH:LINE:COL: ..." and contain what
static void expect_error(const fm_error *err, const char *path, int line,
                         int col, const char *what)
{
    char head[1200];
    snprintf(head, sizeof head, "%s:%d:%d: ", path, line, col);
    if (strncmp(err->msg, head, strlen(head)) || !strstr(err->msg, what))
        fail_msg("expected '%s...%s', got '%s'", head, what, err->msg);
    assert_int_equal(err->code, FM_BADINPUT);
}

static const char *material_ok =
    "name: test\n"
    "source: test values\n"
    "Ktc: 800\nKrc: 200\nKac: 100\n"
    "Kte: 20\nKre: 10\nKae: 2\n"
    "edge_per: ds\n";

// a job around a given path section, with a valid material beside it
static const char *job_text(char *buf, size_t size, const char *path,
                            const char *extra)
{
    put("mat.yaml", material_ok);
    snprintf(buf, size,
             "tool:\n"
             "  diameter: 10\n"
             "  teeth: 2\n"
             "  helix: 30\n"
             "  flute_length: 20\n"
             "material: mat.yaml\n"
             "spindle:\n"
             "  rpm: 10000\n"
             "  direction: M3\n"
             "feed_per_tooth: 0.1\n"
             "stock:\n"
             "  min: [0, 0, -5]\n"
             "  max: [10, 20, 0]\n"
             "  spacing: 0.2\n"
             "%s%s",
             path, extra);
    return buf;
}

static const char *simple_path = "path:\n"
                                 "  start: [0, -6, -1]\n"
                                 "  moves:\n"
                                 "    - to: [0, 26, -1]\n";

//---- materials ----

static void test_material_values(void **state)
{
    (void)state;
    fm_material m;
    fm_error err = {0};
    assert_int_equal(
        fm_material_load(&m, fm_test_src("models/materials/al6060.yaml"),
                         &err), 0);
    assert_true(m.stand_in);
    assert_close(m.kc[0], 631e6, 1e-12, 0);
    assert_close(m.kc[1], 99e6, 1e-12, 0);
    assert_close(m.kc[2], 273e6, 1e-12, 0);
    assert_close(m.ke[0], 13e3, 1e-12, 0);
    assert_close(m.ke[2], 2.8e3, 1e-12, 0);
    assert_int_equal(m.edge_per_ds, 0);
    double ke[3];
    fm_material_edge_dz(&m, 30 * M_PI / 180, ke);
    assert_close(ke[0], 13e3, 1e-12, 0); /* per dz: unchanged */
    assert_int_equal(
        fm_material_load(&m, fm_test_src("models/materials/al7075.yaml"),
                         &err), 0);
    assert_close(m.kc[1], 168.8e6, 1e-12, 0);
    assert_close(m.ke[1], 30.8e3, 1e-12, 0);
    // per edge length: ds = dz / cos(beta) weighs 15.5% more at 30 deg
    const char *p = put("ds.yaml", material_ok);
    assert_int_equal(fm_material_load(&m, p, &err), 0);
    fm_material_edge_dz(&m, 30 * M_PI / 180, ke);
    assert_close(ke[0], 20e3 / cos(30 * M_PI / 180), 1e-12, 0);
    assert_close(ke[0] / 20e3, 1.1547, 1e-4, 0);
}

static void test_material_errors(void **state)
{
    (void)state;
    fm_material m;
    struct {
        const char *text;
        int line, col;
        const char *what;
    } bad[] = {
        {"name: x\nsource: y\nKtc: 800\nKrc: 200\nKac: 100\nKte: 20\n"
         "Kre: 10\nKae: 2\n",
         1, 1, "edge_per"},
        {"name: x\nsource: y\nKtc: 800\nKrc: 2oo\nKac: 100\nKte: 20\n"
         "Kre: 10\nKae: 2\nedge_per: dz\n",
         4, 6, "bad number"},
        {"name: x\nsource: y\nKtc: -800\nKrc: 200\nKac: 100\nKte: 20\n"
         "Kre: 10\nKae: 2\nedge_per: dz\n",
         3, 6, "positive"},
        {"name: x\nsource: y\nKtc: 800\nKrc: 200\nKac: 100\nKte: 20\n"
         "Kre: 10\nKae: 2\nedge_per: dx\n",
         9, 11, "dz, ds"},
        {"name: x\nsource: y\nKtc: 800\nKrc: 200\nKac: 100\nKte: 20\n"
         "Kre: 10\nKae: 2\nedge_per: dz\nKtx: 3\n",
         10, 1, "unknown key"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        fm_error err = {0};
        const char *p = put("bad.yaml", bad[i].text);
        assert_int_equal(fm_material_load(&m, p, &err), FM_BADINPUT);
        expect_error(&err, p, bad[i].line, bad[i].col, bad[i].what);
    }
}

//---- jobs ----

static void test_job_values(void **state)
{
    (void)state;
    fm_job j;
    fm_error err = {0};
    if (fm_job_load(&j, fm_test_src("jobs/face-milling.yaml"), NULL, &err))
        fail_msg("%s", err.msg);
    assert_close(j.mill.tool.diameter, 10e-3, 1e-12, 0);
    assert_int_equal(j.mill.tool.teeth, 2);
    assert_close(j.mill.tool.helix, M_PI / 6, 1e-12, 0);
    assert_int_equal(j.mill.dir, -1);
    assert_close(j.rpm, 11250, 1e-12, 0);
    assert_close(j.feed_per_tooth, 0.13e-3, 1e-12, 0);
    assert_close(j.step, M_PI / 180, 1e-12, 0);
    // cutting feed = f_z N n = 0.13 * 2 * 11250 mm/min
    assert_int_equal(j.path.n, 1);
    assert_close(j.path.move[0].speed, 0.13e-3 * 2 * 11250 / 60, 1e-12, 0);
    assert_close(fm_path_duration(&j.path),
                 0.116 / (0.13e-3 * 2 * 11250 / 60), 1e-12, 0);
    // the cursor walks the path in time
    fm_path_cursor c;
    double x[3];
    fm_path_cursor_init(&c, &j.path);
    fm_path_at(&c, 0, x);
    assert_close(x[1], -8e-3, 1e-12, 0);
    fm_path_at(&c, fm_path_duration(&j.path) / 2, x);
    assert_close(x[1], 50e-3, 1e-12, 0);
    fm_path_at(&c, 1e3, x);
    assert_close(x[1], 108e-3, 1e-12, 0);
    // jobs/face-milling.nc is the same pass
    fm_gcode_ctx ctx = {.rpm = j.rpm, .dir = j.mill.dir,
                        .feed_default = 0, .rapid = j.rapid};
    fm_path g = {{0, -8e-3, 10e-3}, NULL, 0, 0};
    if (fm_gcode_load(&g, fm_test_src("jobs/face-milling.nc"), &ctx, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(g.n, 3);
    assert_false(g.move[1].rapid);
    assert_close(g.move[1].speed, j.path.move[0].speed, 1e-12, 0);
    for (int k = 0; k < 3; k++) {
        assert_close(g.move[0].to[k], j.path.start[k], 1e-12, 1e-9);
        assert_close(g.move[1].to[k], j.path.move[0].to[k], 1e-12, 1e-9);
    }
    fm_path_free(&g);
    fm_job_free(&j);
}

static void test_job_errors(void **state)
{
    (void)state;
    char text[4096];
    struct {
        const char *path, *extra;
        int line, col;
        const char *what;
    } bad[] = {
        // line 15 is the first after the stock section
        {simple_path, "toolz: 3\n", 19, 1, "unknown key 'toolz'"},
        {"path:\n  start: [0, -6]\n  moves:\n    - to: [0, 26, -1]\n", "",
         16, 10, "3 numbers"},
        {"path:\n  start: [0, -6, -1]\n", "", 16, 3, "'moves', 'gcode'"},
        {"path:\n  start: [0, -6, -1]\n  moves:\n    - to: [0, 26, -1]\n"
         "      feed: fast\n",
         "", 19, 13, "bad number"},
        {"path:\n  start: [0, -6, -1]\n  moves:\n    - to: [0, 26, -1]\n"
         "      rapid: true\n      feed: 100\n",
         "", 19, 14, "no feed"},
        {simple_path, "simulation:\n  step: 120\n", 20, 9, "out of range"},
        {simple_path, "simulation:\n  bins: 4\n", 20, 9, "out of range"},
        {"path:\n  start: [0, -6, -1]\n  gcode: nothere.nc\n", "", 0, 0,
         "nothere.nc: cannot open"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        fm_job j;
        fm_error err = {0};
        const char *p = put("job.yaml", job_text(text, sizeof text,
                                                 bad[i].path, bad[i].extra));
        assert_int_equal(fm_job_load(&j, p, NULL, &err), FM_BADINPUT);
        if (bad[i].line)
            expect_error(&err, p, bad[i].line, bad[i].col, bad[i].what);
        else if (!strstr(err.msg, bad[i].what))
            fail_msg("expected '%s' in '%s'", bad[i].what, err.msg);
    }
    // the tool section: a bad value
    const char *p = put("tool.yaml",
                        "tool:\n  diameter: 10\n  teeth: 2.5\n  helix: 30\n"
                        "  flute_length: 20\n");
    fm_job j;
    fm_error err = {0};
    assert_int_equal(fm_job_load(&j, p, NULL, &err), FM_BADINPUT);
    expect_error(&err, p, 3, 10, "integer");
    // the material error is reported in the material file
    put("mat2.yaml", "name: x\nsource: y\nKtc: 800\n");
    p = put("job2.yaml", "tool:\n  diameter: 10\n  teeth: 2\n  helix: 30\n"
                         "  flute_length: 20\nmaterial: mat2.yaml\n");
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_job_load(&j, p, NULL, &err), FM_BADINPUT);
    assert_non_null(strstr(err.msg, "mat2.yaml:1:1: missing 'Kte'"));
    // sections of other readers are accepted only when named
    static const char *const robot[] = {"robot", NULL};
    p = put("job3.yaml", job_text(text, sizeof text, simple_path,
                                  "robot: {model: x}\n"));
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_job_load(&j, p, NULL, &err), FM_BADINPUT);
    assert_int_equal(fm_job_load(&j, p, robot, &err), 0);
    fm_job_free(&j);
}

//---- G-code ----

static void test_gcode_values(void **state)
{
    (void)state;
    fm_gcode_ctx ctx = {.rpm = 10000, .dir = -1, .feed_default = 0.01,
                        .rapid = 0.1};
    fm_path p = {{0, 0, 0}, NULL, 0, 0};
    fm_error err = {0};
    const char *f = put("a.nc",
                        "%\n"
                        "(inch, incremental)\n"
                        "G20 G91 S10000 M3\n"
                        "G1 X1 F10 ; one inch at 10 in/min\n"
                        "Y-0.5\n"
                        "G21 G90\n"
                        "G0 Z5.\n"
                        "g1 x.5 y-1.25\n"
                        "M5\n"
                        "G0 Z20\n"
                        "%\n");
    assert_int_equal(fm_gcode_load(&p, f, &ctx, &err), 0);
    assert_int_equal(p.n, 5);
    assert_close(p.move[0].to[0], 25.4e-3, 1e-12, 0);
    assert_close(p.move[0].speed, 10 * 25.4e-3 / 60, 1e-12, 0);
    assert_int_equal(p.move[0].line, 4);
    assert_close(p.move[1].to[1], -12.7e-3, 1e-12, 0);
    assert_close(p.move[1].to[0], 25.4e-3, 1e-12, 0);
    assert_true(p.move[2].rapid);
    assert_close(p.move[2].speed, 0.1, 1e-12, 0);
    assert_close(p.move[2].to[2], 5e-3, 1e-12, 0);
    assert_close(p.move[3].to[0], 0.5e-3, 1e-12, 0);
    assert_close(p.move[3].to[1], -1.25e-3, 1e-12, 0);
    // F stays modal in its units: 10 in/min after G21 too
    assert_close(p.move[3].speed, 10 * 25.4e-3 / 60, 1e-12, 0);
    fm_path_free(&p);
}

static void test_gcode_errors(void **state)
{
    (void)state;
    fm_gcode_ctx ctx = {.rpm = 10000, .dir = -1, .feed_default = 0.01,
                        .rapid = 0.1};
    struct {
        const char *text;
        int line, col;
        const char *what;
    } bad[] = {
        {"G21\nG90\nG1 X1\nG2 X3 Y1 I1\n", 4, 1, "unsupported G-code 'G2'"},
        {"G1 X1 Y2\nN10 G1 X2\n", 2, 1, "unsupported word 'N10'"},
        {"G1 X1\nG1 Y2 T1\n", 2, 7, "unsupported word 'T1'"},
        {"G1 X1\nS12000\n", 2, 1, "spindle speed"},
        {"M4\n", 1, 1, "direction"},
        {"M6\n", 1, 1, "unsupported M-code 'M6'"},
        {"X1 Y2\n", 1, 1, "without a motion mode"},
        {"G1 X1\nM5\nG0 Z10\nG1 X3\n", 4, 1, "spindle stopped"},
        {"G1 X1 (comment\n", 1, 7, "unclosed comment"},
        {"G1 X1\nG1 X2 X3\n", 2, 7, "repeated"},
        {"G1 X1\nG1 Y\n", 2, 4, "needs a decimal number"},
        {"G1 X1\nG1 Y1e3\n", 2, 6, "unsupported word 'E3'"},
        {"G1 X1\nG1 Y2 F0\n", 2, 7, "feed F must be positive"},
        {"G1 X1\nG1 Y2 # 3\n", 2, 7, "unexpected character '#'"},
        {"G1.5 X1\n", 1, 1, "unsupported G-code 'G1.5'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        fm_path p = {{0, 0, 0}, NULL, 0, 0};
        fm_error err = {0};
        const char *f = put("bad.nc", bad[i].text);
        assert_int_equal(fm_gcode_load(&p, f, &ctx, &err), FM_BADINPUT);
        expect_error(&err, f, bad[i].line, bad[i].col, bad[i].what);
        fm_path_free(&p);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_material_values),
        cmocka_unit_test(test_material_errors),
        cmocka_unit_test(test_job_values),
        cmocka_unit_test(test_job_errors),
        cmocka_unit_test(test_gcode_values),
        cmocka_unit_test(test_gcode_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
