/* test_urdf.c: URDF import: tree order, name mapping, inertial rotation,
 * the overlay, the benchmark chain, atomic output and every error class
 * with its line. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "generator/model_int.h"
#include "generator/topo.h"

typedef struct fx {
    char dir[256];
    char out[512];
} fx;

static int setup(void **state)
{
    fx *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "%s", fm_test_tmpdir());
    snprintf(f->out, sizeof f->out, "%s/model.yaml", f->dir);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fx *f = *state;
    unlink(f->out);
    rmdir(f->dir);
    free(f);
    return 0;
}

static const char *data(const char *name)
{
    static char rel[256];
    snprintf(rel, sizeof rel, "tests/data/models/urdf/%s", name);
    return fm_test_src(rel);
}

// import and read the result back as a model
static void import_ok(fx *f, const char *urdf, const char *overlay,
                      const char *tcp, fm_topo *t)
{
    fm_error err = {0};
    char ov[1024] = "";
    if (overlay)
        snprintf(ov, sizeof ov, "%s", data(overlay));
    char in[1024];
    snprintf(in, sizeof in, "%s", urdf[0] == '/' ? urdf : data(urdf));
    if (fm_urdf_import(in, overlay ? ov : NULL, tcp, f->out, &err)) {
        print_error("import %s: %s\n", urdf, err.msg);
        fail();
    }
    if (fm_topo_read_yaml(f->out, t, &err)) {
        print_error("read back %s: %s\n", urdf, err.msg);
        fail();
    }
}

static int body_index(const fm_topo *t, const char *name)
{
    for (int i = 0; i < t->nbody; i++)
        if (strcmp(t->body[i].name, name) == 0)
            return i;
    return -1;
}

//---- good input ----

static void test_tree(void **state)
{
    fx *f = *state;
    fm_topo t;
    import_ok(f, "tree.urdf", NULL, NULL, &t);
    assert_string_equal(t.name, "tree_bot");
    // depth-first from the root 'world', children in the file's joint
    // order; 'arm-1' and '2nd_arm' mapped to identifiers
    static const char *const order[] = {"arm_1", "n_2nd_arm", "tool",
                                        "dummy", "slider"};
    static const int parent[] = {-1, 0, 1, 0, -1};
    assert_int_equal(t.nbody, 5);
    for (int i = 0; i < 5; i++) {
        assert_string_equal(t.body[i].name, order[i]);
        assert_int_equal(t.body[i].parent, parent[i]);
    }
    assert_int_equal(fm_topo_ndof(&t), 3);
    assert_int_equal(t.body[0].joint, FM_JOINT_REVOLUTE); // continuous
    assert_true(t.body[0].axis[2] == 1);                 // normalised
    assert_int_equal(t.body[4].joint, FM_JOINT_PRISMATIC);
    assert_true(t.body[4].axis[0] == 1);                 // URDF default
    assert_int_equal(t.body[2].joint, FM_JOINT_FIXED);
    assert_true(t.body[2].origin_rpy[0] == M_PI);
    assert_true(t.body[0].origin_xyz[2] == 0.5);
    // inertial rpy = quarter turn about z: ixx and iyy swap in link axes
    assert_close(t.body[0].inertia[0], 0.2, 1e-15, 0);
    assert_close(t.body[0].inertia[1], 0.1, 1e-15, 0);
    assert_close(t.body[0].inertia[2], 0.25, 1e-15, 0);
    assert_true(t.body[0].inertia[3] == 0); // noise snapped
    assert_true(t.body[0].com[0] == 0.1);
    // point masses and massless links
    assert_close(t.body[4].mass, 1.5, 1e-15, 0);
    assert_close(t.body[2].com[2], 0.02, 1e-15, 0);
    assert_true(t.body[3].mass == 0);
    // default TCP: the last link in depth-first order
    assert_int_equal(t.tcp_body, 4);
    fm_topo_free(&t);

    import_ok(f, "tree.urdf", NULL, "tool", &t);
    assert_int_equal(t.tcp_body, 2);
    fm_topo_free(&t);
}

static void test_overlay(void **state)
{
    fx *f = *state;
    fm_topo t;
    import_ok(f, "tree.urdf", "overlay.yaml", NULL, &t);
    // shoulder: actuated + z, x, y springs; elbow: + torsion; rail: spring
    assert_int_equal(fm_topo_ndof(&t), 7);
    int s = body_index(&t, "arm_1");
    assert_true(s >= 0 && t.body[s].actuated);
    assert_close(t.body[s].armature, 0.5, 1e-15, 0);
    assert_string_equal(t.body[s + 1].name, "arm_1_z");
    assert_string_equal(t.body[s + 3].name, "arm_1_y");
    int e = body_index(&t, "n_2nd_arm_t");
    assert_true(e >= 0);
    assert_int_equal(t.body[e].flex, FM_FLEX_JOINT);
    int r = body_index(&t, "slider");
    assert_false(t.body[r].actuated);
    assert_close(t.param[t.body[r].k_param].value, 1e6, 1e-15, 0);
    assert_close(t.param[t.body[r].d_param].value, 50, 1e-15, 0);
    assert_int_equal(t.nparam, 10);
    static const char *const names[] = {"k_arm_1_z", "d_arm_1_z", "k_arm_1_x",
                                        "d_arm_1_x", "k_arm_1_y", "d_arm_1_y",
                                        "k_n_2nd_arm_t", "d_n_2nd_arm_t",
                                        "k_slider", "d_slider"};
    static const double vals[] = {1e5, 10, 2e5, 20, 3e5, 30, 4e4, 4, 1e6, 50};
    for (int i = 0; i < 10; i++) {
        assert_string_equal(t.param[i].name, names[i]);
        assert_close(t.param[i].value, vals[i], 1e-15, 0);
    }
    fm_topo_free(&t);
}

// the benchmark robot: 40 revolute DOFs, a mass at every link
static void test_chain40(void **state)
{
    fx *f = *state;
    fm_topo t;
    import_ok(f, fm_test_src("models/chain40.urdf"), NULL, NULL, &t);
    assert_int_equal(t.nbody, 40);
    assert_int_equal(fm_topo_ndof(&t), 40);
    for (int i = 0; i < 40; i++) {
        const fm_body *b = &t.body[i];
        char name[16];
        snprintf(name, sizeof name, "link%d", i + 1);
        assert_string_equal(b->name, name);
        assert_int_equal(b->parent, i - 1);
        assert_true(b->actuated && b->mass > 0);
        // rotating the inertia keeps its invariants: trace and determinant
        // of the file's principal moments
        double a = 0.010 + 0.001 * ((i + 1) % 7);
        double bb = 0.012 + 0.0015 * ((i + 1) % 3);
        double c = 0.006 + 0.0005 * ((i + 1) % 4);
        const double *I = b->inertia;
        double det = I[0] * (I[1] * I[2] - I[5] * I[5]) -
                     I[3] * (I[3] * I[2] - I[4] * I[5]) +
                     I[4] * (I[3] * I[5] - I[1] * I[4]);
        assert_close(I[0] + I[1] + I[2], a + bb + c, 1e-14, 0);
        assert_close(det, a * bb * c, 1e-12, 0);
        assert_true(I[3] != 0 && I[4] != 0 && I[5] != 0); // generic
    }
    assert_int_equal(t.tcp_body, 39);
    fm_topo_free(&t);

    // the shipped YAML is this import
    fm_topo s;
    fm_error err = {0};
    assert_int_equal(fm_topo_read_yaml(fm_test_src("models/chain40.yaml"),
                                       &s, &err), 0);
    import_ok(f, fm_test_src("models/chain40.urdf"), NULL, NULL, &t);
    assert_int_equal(s.nbody, t.nbody);
    for (int i = 0; i < t.nbody; i++)
        assert_memory_equal(&s.body[i].origin_xyz, &t.body[i].origin_xyz,
                            offsetof(fm_body, line) -
                                offsetof(fm_body, origin_xyz));
    fm_topo_free(&s);
    fm_topo_free(&t);
}

//---- bad input ----

static void test_bad_urdf(void **state)
{
    fx *f = *state;
    static const struct { const char *file, *where, *what; } cases[] = {
        {"bad_xml.urdf", "38:1", "malformed XML"},
        {"bad_root.urdf", "2:1", "the root element must be <robot>"},
        {"bad_floating.urdf", "27:1", "type 'floating' is not supported"},
        {"bad_unknown_link.urdf", "28:1", "unknown link 'slide'"},
        {"bad_two_parents.urdf", "27:1", "link '2nd_arm' is the child of two"
                                         " joints ('elbow' and 'rail')"},
        {"bad_two_roots.urdf", "11:1", "links 'world' and 'slider' both "
                                       "have no parent joint"},
        {"bad_loop.urdf", "3:1", "link 'arm-1' is on a loop"},
        {"bad_number.urdf", "24:1", "xyz=\"0.4 0 nan\" of <origin>: "
                                    "expected 3 numbers"},
        {"bad_number_count.urdf", "24:1", "expected 3 numbers"},
        {"bad_inertia.urdf", "14:1", "triangle inequality"},
        {"bad_mass.urdf", "11:1", "negative mass"},
        {"bad_reserved_name.urdf", "16:1", "link name 'sqrt' (as 'sqrt') is "
                                           "reserved"},
        {"bad_name_clash.urdf", "16:1", "links 'arm-1' and 'arm_1' both map"},
        {"bad_zero_axis.urdf", "25:1", "joint 'elbow': zero axis"},
        {"bad_mimic.urdf", "26:1", "mimic joints are not supported"},
        {"bad_dup_link.urdf", "16:1", "link 'tool' is defined twice"},
        {"no_dof.urdf", "2:1", "no moving joint"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[1024], head[1100];
        snprintf(path, sizeof path, "%s", data(cases[i].file));
        snprintf(head, sizeof head, "%s:%s: ", path, cases[i].where);
        fm_error err = {0};
        int rc = fm_urdf_import(path, NULL, NULL, f->out, &err);
        if (rc != -1 || err.code != FM_BADINPUT ||
            strncmp(err.msg, head, strlen(head)) != 0 ||
            !strstr(err.msg, cases[i].what)) {
            print_error("%s: expected \"%s%s\", got rc %d code %d \"%s\"\n",
                        cases[i].file, head, cases[i].what, rc, err.code,
                        err.msg);
            fail();
        }
        assert_int_equal(access(f->out, F_OK), -1); // nothing written
    }
}

static void test_bad_overlay(void **state)
{
    fx *f = *state;
    static const struct { const char *file, *where, *what; } cases[] = {
        {"bad_overlay_joint.yaml", "2:1", "no joint 'wrist'"},
        {"bad_overlay_fixed.yaml", "1:1", "joint 'flange' is fixed"},
        {"bad_overlay_prismatic.yaml", "1:19", "'rail' is prismatic"},
        {"bad_overlay_unact_arm.yaml", "1:21", "takes no armature"},
        {"bad_overlay_missing_d.yaml", "2:15", "missing 'd'"},
        {"bad_overlay_key.yaml", "1:9", "unknown key 'stiffness'"},
    };
    char urdf[1024];
    snprintf(urdf, sizeof urdf, "%s", data("tree.urdf"));
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[1024], head[1100];
        snprintf(path, sizeof path, "%s", data(cases[i].file));
        snprintf(head, sizeof head, "%s:%s: ", path, cases[i].where);
        fm_error err = {0};
        int rc = fm_urdf_import(urdf, path, NULL, f->out, &err);
        if (rc != -1 || err.code != FM_BADINPUT ||
            strncmp(err.msg, head, strlen(head)) != 0 ||
            !strstr(err.msg, cases[i].what)) {
            print_error("%s: expected \"%s%s\", got rc %d code %d \"%s\"\n",
                        cases[i].file, head, cases[i].what, rc, err.code,
                        err.msg);
            fail();
        }
    }
    // the TCP link must exist and move
    fm_error err = {0};
    assert_int_equal(fm_urdf_import(urdf, NULL, "nope", f->out, &err), -1);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_non_null(strstr(err.msg, "no link 'nope' for the TCP"));
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_urdf_import(urdf, NULL, "world", f->out, &err), -1);
    assert_non_null(strstr(err.msg, "tree.urdf:10:1: the TCP cannot be on "
                                    "the root link"));
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_urdf_import("/nonexistent.urdf", NULL, NULL, f->out,
                                    &err), -1);
    assert_int_equal(err.code, FM_BADINPUT);
}

// mutated URDFs and overlays never crash the importer; failures are
// bad-input messages naming the file
static void test_mutations_never_crash(void **state)
{
    fx *f = *state;
    static const char alphabet[] = "<>/=\" '\n!-?&;0123456789.eEnamelikjot";
    char path[600];
    snprintf(path, sizeof path, "%s/m.urdf", f->dir);
    FILE *in = fopen(data("tree.urdf"), "rb");
    assert_non_null(in);
    char orig[8192];
    size_t len = fread(orig, 1, sizeof orig, in);
    fclose(in);
    char buf[8300];
    uint64_t s = 7;
    int nbad = 0;
    for (int it = 0; it < 300; it++) {
        memcpy(buf, orig, len);
        size_t n = len;
        for (int e = 0; e < 2; e++) {
            size_t at = (size_t)fm_test_rand(&s, 0, (double)n);
            int kind = (int)fm_test_rand(&s, 0, 3);
            if (kind == 0) {
                buf[at] = alphabet[(int)fm_test_rand(&s, 0,
                                                     sizeof alphabet - 1)];
            } else if (kind == 1) {
                size_t k = 1 + (size_t)fm_test_rand(&s, 0, 8);
                if (at + k > n)
                    k = n - at;
                memmove(buf + at, buf + at + k, n - at - k);
                n -= k;
            } else {
                n = at;
            }
        }
        FILE *o = fopen(path, "wb");
        fwrite(buf, 1, n, o);
        fclose(o);
        fm_error err = {0};
        if (fm_urdf_import(path, NULL, NULL, f->out, &err) == 0) {
            fm_topo t;
            fm_error e2 = {0};
            // what the importer accepts, the reader accepts too
            if (fm_topo_read_yaml(f->out, &t, &e2)) {
                print_error("mutation %d: written model rejected: %s\n", it,
                            e2.msg);
                fail();
            }
            fm_topo_free(&t);
            continue;
        }
        nbad++;
        if (err.code != FM_BADINPUT || strncmp(err.msg, path,
                                               strlen(path)) != 0) {
            print_error("mutation %d: code %d \"%s\"\n", it, err.code,
                        err.msg);
            fail();
        }
    }
    assert_true(nbad > 100);
    unlink(path);
}

// a failed import leaves the previous output as it was
static void test_atomic_output(void **state)
{
    fx *f = *state;
    FILE *o = fopen(f->out, "w");
    fputs("previous\n", o);
    fclose(o);
    fm_error err = {0};
    assert_int_equal(fm_urdf_import(data("bad_mass.urdf"), NULL, NULL, f->out,
                                    &err), -1);
    char buf[64] = "";
    o = fopen(f->out, "r");
    assert_non_null(fgets(buf, sizeof buf, o));
    fclose(o);
    assert_string_equal(buf, "previous\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_tree, setup, teardown),
        cmocka_unit_test_setup_teardown(test_overlay, setup, teardown),
        cmocka_unit_test_setup_teardown(test_chain40, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_urdf, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_overlay, setup, teardown),
        cmocka_unit_test_setup_teardown(test_atomic_output, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mutations_never_crash, setup,
                                        teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
