/* test_urdf.c: URDF import: tree order, name mapping, inertial rotation,
 * the overlay, the benchmark chain, atomic output and every error class
 * with its line; what real files need (tests/data/models/urdf/, one file
 * per case): renamed and colliding names, a robot without a name,
 * inertias kept, corrected or refused, inertials welded to the base and
 * rounding noise for zero, mimic joints against a closed form
 * and against the same robot frozen, --freeze, limits and joint dynamics
 * through the model, the generated header and fm_model. */
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/lapack.h"
#include "generator/dyn.h"
#include "generator/emit.h"
#include "generator/model_int.h"
#include "generator/topo.h"
#include "load/load.h"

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
        {"bad_floating.urdf", "27:1", "joint 'rail' is floating: flexmill "
         "models fixed-base machines (the root link is the base); weld it "
         "at its origin with --freeze rail"},
        {"bad_unknown_link.urdf", "28:1", "unknown link 'slide'"},
        {"bad_two_parents.urdf", "27:1", "link '2nd_arm' is the child of two"
                                         " joints ('elbow' and 'rail')"},
        {"bad_two_roots.urdf", "11:1", "links 'world' and 'slider' both "
                                       "have no parent joint"},
        {"bad_loop.urdf", "3:1", "link 'arm-1' is on a loop"},
        {"bad_number.urdf", "24:1", "xyz=\"0.4 0 nan\" of <origin>: "
                                    "expected 3 numbers"},
        {"bad_number_count.urdf", "24:1", "expected 3 numbers"},
        {"bad_mass.urdf", "11:1", "negative mass"},
        {"bad_zero_axis.urdf", "25:1", "joint 'elbow': zero axis"},
        {"bad_dup_link.urdf", "16:1", "link 'tool' is defined twice"},
        {"no_dof.urdf", "2:1", "no moving joint"},
        {"bad_inertia_negative.urdf", "6:1", "link 'arm': the inertia has a "
         "negative principal moment (principal moments -0.01, 0.01, 0.03), "
         "beyond the rounding of the file's digits"},
        {"bad_only_floating.urdf", "5:1", "the only movable joint of the "
         "robot is floating ('free'): flexmill models fixed-base machines"},
        {"bad_xacro.urdf", "3:1", "<xacro:include> is xacro, not URDF: "
         "expand it first: xacro ROBOT.urdf.xacro > ROBOT.urdf"},
        {"bad_xacro_subst.urdf", "6:1", "<origin> has a xacro ${...} or "
         "$(...) substitution: this is xacro, not URDF"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[1024], head[1100];
        snprintf(path, sizeof path, "%s", data(cases[i].file));
        snprintf(head, sizeof head, "%s:%s: ", path, cases[i].where);
        fm_error err = {0};
        int rc = fm_urdf_import(path, NULL, NULL, f->out, &err);
        if (rc != FM_BADINPUT || err.code != FM_BADINPUT ||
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
        if (rc != FM_BADINPUT || err.code != FM_BADINPUT ||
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
    assert_int_equal(fm_urdf_import(urdf, NULL, "nope", f->out, &err),
                     FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_non_null(strstr(err.msg, "no link 'nope' for the TCP"));
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_urdf_import(urdf, NULL, "world", f->out, &err),
                     FM_BADINPUT);
    assert_non_null(strstr(err.msg, "tree.urdf:10:1: the TCP cannot be on "
                                    "the root link"));
    memset(&err, 0, sizeof err);
    assert_int_equal(fm_urdf_import("/nonexistent.urdf", NULL, NULL, f->out,
                                    &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
}

// mutated URDFs and overlays never crash the importer; failures are
// bad-input messages naming the file
// one file's mutations: every import either succeeds and reads back, or
// fails as bad input naming the file; returns how many failed
static int mutate_file(fx *f, const char *name, int iters)
{
    static const char alphabet[] = "<>/=\" '\n!-?&;0123456789.eEnamelikjot";
    char path[600];
    snprintf(path, sizeof path, "%s/m.urdf", f->dir);
    FILE *in = fopen(data(name), "rb");
    assert_non_null(in);
    char orig[8192];
    size_t len = fread(orig, 1, sizeof orig, in);
    fclose(in);
    char buf[8300];
    uint64_t s = 7;
    int nbad = 0;
    for (int it = 0; it < iters; it++) {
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
                print_error("%s, mutation %d: written model rejected: %s\n",
                            name, it, e2.msg);
                fail();
            }
            fm_topo_free(&t);
            continue;
        }
        nbad++;
        if (err.code != FM_BADINPUT || strncmp(err.msg, path,
                                               strlen(path)) != 0) {
            print_error("%s, mutation %d: code %d \"%s\"\n", name, it,
                        err.code, err.msg);
            fail();
        }
    }
    unlink(path);
    return nbad;
}

// the kinematics-only file goes through the geometry reader: its shapes
// parse, its meshes are not found beside the mutated copy
static void test_mutations_never_crash(void **state)
{
    fx *f = *state;
    assert_true(mutate_file(f, "tree.urdf", 300) > 100);
    assert_true(mutate_file(f, "kinematic.urdf", 200) > 100);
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
                                    &err), FM_BADINPUT);
    char buf[64] = "";
    o = fopen(f->out, "r");
    assert_non_null(fgets(buf, sizeof buf, o));
    fclose(o);
    assert_string_equal(buf, "previous\n");
}

//---- what real files need ----

// the notes of one import, one per line
typedef struct notes {
    char text[16384];
} notes;

static void collect(void *ctx, const char *msg)
{
    notes *n = ctx;
    size_t len = strlen(n->text);
    snprintf(n->text + len, sizeof n->text - len, "%s\n", msg);
}

// import a test file with options; notes collected into n (may be NULL)
static int import_with(fx *f, const char *urdf, fm_urdf_opts *o, notes *n,
                       fm_error *err)
{
    char in[1024];
    snprintf(in, sizeof in, "%s", data(urdf));
    if (n) {
        n->text[0] = 0;
        o->note = collect;
        o->note_ctx = n;
    }
    return fm_urdf_import_opts(in, f->out, o, err);
}

// import with options and read the model back; fails the test on error
static void import_opts_ok(fx *f, const char *urdf, fm_urdf_opts *o,
                           notes *n, fm_topo *t)
{
    fm_error err = {0};
    if (import_with(f, urdf, o, n, &err)) {
        print_error("import %s: %s\n", urdf, err.msg);
        fail();
    }
    if (fm_topo_read_yaml(f->out, t, &err)) {
        print_error("read back %s: %s\n", urdf, err.msg);
        fail();
    }
}

// 1 if the written YAML holds the text
static int yaml_has(const fx *f, const char *text)
{
    FILE *in = fopen(f->out, "rb");
    static char buf[65536];
    size_t n = in ? fread(buf, 1, sizeof buf - 1, in) : 0;
    if (in)
        fclose(in);
    buf[n] = 0;
    return strstr(buf, text) != NULL;
}

#define assert_has(hay, needle)                                            \
    do {                                                                   \
        if (!strstr((hay), (needle))) {                                    \
            print_error("no \"%s\" in:\n%s\n", (needle), (hay));           \
            fail();                                                        \
        }                                                                  \
    } while (0)

// 'base' (ROS-Industrial), names that would clash, reserved words and
// prefixes: renamed, each rename noted and kept in the YAML
static void test_names(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "names.urdf", &o, &n, &t);
    static const char *const body[] = {"base_2", "arm_1_2", "arm_1",
                                       "arm_1_3", "sqrt_", "n_fm_tool",
                                       "base_"};
    assert_int_equal(t.nbody, 7);
    for (int i = 0; i < 7; i++)
        assert_string_equal(t.body[i].name, body[i]);
    assert_has(n.text, "names.urdf:5:1: note: link 'base' is body 'base_2' "
                       "('base' names the world frame of flexmill models)");
    assert_has(n.text, "names.urdf:6:1: note: link 'arm-1' is body 'arm_1_2' "
                       "(another link maps to the same name)");
    assert_has(n.text, "names.urdf:8:1: note: link 'arm.1' is body 'arm_1_3'");
    assert_has(n.text, "link 'sqrt' is body 'sqrt_' (reserved in generated C)");
    assert_has(n.text, "link 'fm_tool' is body 'n_fm_tool'");
    assert_null(strstr(n.text, "'arm_1' is body")); // kept as in the file
    assert_null(strstr(n.text, "'base_' is body"));
    assert_true(yaml_has(f, "# renamed: link 'base' is body 'base_2'"));
    assert_true(yaml_has(f, "- name: arm_1_2            # URDF joint 'j1', "
                            "link 'arm-1'"));
    fm_topo_free(&t);
}

// a <robot> without a name is named after the file, with a warning
static void test_no_name(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "no_name.urdf", &o, &n, &t);
    assert_string_equal(t.name, "no_name");
    assert_has(n.text, "no_name.urdf:3:1: warning: the <robot> has no name: "
                       "named 'no_name' after the file");
    assert_true(yaml_has(f, "# the <robot> has no name"));
    fm_topo_free(&t);
}

// the root's inertia is never looked at; a rod's izz = 0 is physical; a
// triangle violation is kept with a warning, corrected by --fix-inertia,
// refused by --strict, as is the rod there
static void test_inertia_policies(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "inertia.urdf", &o, &n, &t);
    assert_int_equal(t.nbody, 2);
    const fm_body *rod = &t.body[0], *plate = &t.body[1];
    assert_true(rod->inertia[2] == 0 && rod->inertia[0] == 0.00012);
    assert_false(rod->inertia_unchecked);
    assert_true(plate->inertia[2] == 0.021);
    assert_true(plate->inertia_unchecked);
    assert_has(n.text, "inertia.urdf:15:1: warning: link 'plate': principal "
                       "moments 0.01, 0.01, 0.021 violate the triangle "
                       "inequality (I1 + I2 >= I3) by 4.8%: kept as is "
                       "(--fix-inertia corrects it, --strict refuses it)");
    assert_null(strstr(n.text, "'rod'"));
    assert_null(strstr(n.text, "'root'"));
    assert_true(yaml_has(f, "unchecked: true}"));
    fm_topo_free(&t);

    o.inertia = FM_URDF_FIX;
    import_opts_ok(f, "inertia.urdf", &o, &n, &t);
    plate = &t.body[1];
    assert_close(plate->inertia[2], 0.02, 1e-15, 0);
    assert_true(plate->inertia[0] == 0.01 && plate->inertia[1] == 0.01);
    assert_false(plate->inertia_unchecked);
    assert_has(n.text, "note: link 'plate': principal moments 0.01, 0.01, "
                       "0.021 violate the triangle inequality (I1 + I2 >= I3)"
                       " by 4.8%: corrected to 0.01, 0.01, 0.02 "
                       "(--fix-inertia)");
    fm_topo_free(&t);

    o.inertia = FM_URDF_STRICT;
    fm_error err = {0};
    assert_int_equal(import_with(f, "inertia.urdf", &o, NULL, &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_has(err.msg, "inertia.urdf:11:1: link 'rod': inertia is not "
                        "positive definite (--strict)");
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "bad_inertia.urdf", &o, NULL, &err), FM_BADINPUT);
    assert_has(err.msg, "bad_inertia.urdf:14:1: link '2nd_arm': principal "
                        "moments of inertia violate the triangle inequality");
    // by default the same file imports
    o.inertia = FM_URDF_KEEP;
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "bad_inertia.urdf", &o, NULL, &err), 0);
}

// an inertial no mass distribution has, on a link welded to the base
// (TIAGo's antennas), is not imported, noted; on a link that moves it is
// refused, and once the joint above it is frozen it is welded too
static void test_welded_inertial(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    fm_error err = {0};
    assert_int_equal(import_with(f, "welded.urdf", &o, &n, &err), FM_BADINPUT);
    assert_has(err.msg, "welded.urdf:16:1: link 'camera': negative mass -0.2");
    assert_has(n.text, "welded.urdf:9:1: note: link 'antenna' is welded to "
                       "the base: the inertia has a negative principal moment "
                       "(principal moments -0.01, 0.01, 0.03), beyond the "
                       "rounding of the file's digits: no mass distribution "
                       "has it; its inertial is not imported (it cannot "
                       "reach M)");
    fm_urdf_freeze pan = {"pan", 0};
    o.freeze = &pan;
    o.nfreeze = 1;
    import_opts_ok(f, "welded.urdf", &o, &n, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    const fm_body *ant = &t.body[body_index(&t, "antenna")];
    const fm_body *cam = &t.body[body_index(&t, "camera")];
    assert_true(ant->mass == 0 && cam->mass == 0);
    for (int a = 0; a < 6; a++)
        assert_true(ant->inertia[a] == 0 && cam->inertia[a] == 0);
    assert_true(t.body[body_index(&t, "arm")].mass == 1);
    assert_has(n.text, "welded.urdf:16:1: note: link 'camera' is welded to "
                       "the base: negative mass -0.2; its inertial is not "
                       "imported (it cannot reach M)");
    assert_true(yaml_has(f, "# URDF inertial not imported: welded to the "
                            "base, negative mass -0.2"));
    fm_topo_free(&t);
}

// inertia entries all below mass x (1 um)^2 are rounding noise for zero
// (iCub's reduced model): a point mass, noted; --strict still refuses them
static void test_noise_inertia(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "noise_inertia.urdf", &o, &n, &t);
    const fm_body *hip = &t.body[0];
    assert_true(hip->mass == 0.5 && hip->com[2] == -0.1);
    for (int a = 0; a < 6; a++)
        assert_true(hip->inertia[a] == 0);
    assert_has(n.text, "noise_inertia.urdf:8:1: note: link 'hip': inertia "
                       "entries below mass x (1 um)^2 (largest 5.42e-20): a "
                       "point mass");
    assert_true(yaml_has(f, "# URDF inertia below mass x (1 um)^2 (largest "
                            "5.42e-20): a point mass"));
    fm_topo_free(&t);

    o.inertia = FM_URDF_STRICT;
    fm_error err = {0};
    assert_int_equal(import_with(f, "noise_inertia.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "noise_inertia.urdf:8:1: link 'hip': inertia is not "
                        "positive definite (--strict)");
}

// M, F_gravity, h, J and Jdot*qd of a model at (q, qd), by the generator's
// expressions
typedef struct eval {
    double M[64], g[8], h[8], J[48], jd[6];
} eval;

static void eval_at(const fm_topo *t, const double *q, const double *qd,
                    eval *e)
{
    fm_dyn d;
    fm_error err = {0};
    if (fm_dyn_build(t, &d, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    int n = d.ndof;
    assert_true(n <= 8);
    fm_ex_eval_many(d.pool, d.out[FM_MASS], n * n, q, qd, NULL, NULL, e->M);
    fm_ex_eval_many(d.pool, d.out[FM_F_GRAVITY], n, q, qd, NULL, NULL, e->g);
    fm_ex_eval_many(d.pool, d.out[FM_H], n, q, qd, NULL, NULL, e->h);
    fm_ex_eval_many(d.pool, d.out[FM_J_TCP], 6 * n, q, qd, NULL, NULL, e->J);
    fm_ex_eval_many(d.pool, d.out[FM_JDQD_TCP], 6, q, qd, NULL, NULL, e->jd);
    fm_dyn_free(&d);
}

// two links geared by a mimic ratio r and offset o: b turns by r q + o
// relative to a, so its absolute angle is phi = (1 + r) q + o and
//   M = Ia + ma la^2 + (Ib + mb lb^2)(1 + r)^2 + mb L^2
//       + 2 mb L lb (1 + r) cos(r q + o)
//   F_g = g [ma la c(q) + mb (L c(q) + lb (1 + r) c(phi))]
//   h = -mb L lb (1 + r) r sin(r q + o) qd^2
// (axes along y, gravity -z: a point at distance l along the link's x is
// at l (cos, 0, -sin) of its angle); the TCP, 0.4 along b, moves with
// dx/dq = -L s(q) - 0.4 (1 + r) s(phi)
static void test_mimic_gear(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    fm_topo t;
    import_opts_ok(f, "gear.urdf", &o, NULL, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    assert_int_equal(t.nbody, 3);
    const fm_body *b = &t.body[1];
    assert_string_equal(b->name, "b");
    assert_true(b->mimic && b->mimic_of == 0);
    assert_true(b->mimic_mult == -0.5 && b->mimic_off == 0.3);
    assert_int_equal(b->limits, 0); // a mimic has no limits of its own
    assert_true(yaml_has(f, "mimic: {leader: a, multiplier: -0.5, offset: "
                            "0.3}"));
    const double ma = 2, la = 0.3, Ia = 0.05, mb = 1.5, lb = 0.2, Ib = 0.02;
    const double L = 0.5, r = -0.5, off = 0.3, g = 9.81;
    for (double q = -1.3; q < 2; q += 0.45) {
        double qv[1] = {q}, qd[1] = {0.7}, ph = (1 + r) * q + off;
        eval e;
        eval_at(&t, qv, qd, &e);
        double M = Ia + ma * la * la + (Ib + mb * lb * lb) * (1 + r) * (1 + r) +
                   mb * L * L + 2 * mb * L * lb * (1 + r) * cos(r * q + off);
        double Fg = g * (ma * la * cos(q) +
                         mb * (L * cos(q) + lb * (1 + r) * cos(ph)));
        double h = -mb * L * lb * (1 + r) * r * sin(r * q + off) * qd[0] *
                   qd[0];
        double Jx = -L * sin(q) - 0.4 * (1 + r) * sin(ph);
        double Jz = -L * cos(q) - 0.4 * (1 + r) * cos(ph);
        double ax = (-L * cos(q) - 0.4 * (1 + r) * (1 + r) * cos(ph)) *
                    qd[0] * qd[0];
        assert_close(e.M[0], M, 1e-13, 1e-15);
        assert_close(e.g[0], Fg, 1e-13, 1e-13);
        assert_close(e.h[0], h, 1e-12, 1e-15);
        assert_close(e.J[0], Jx, 1e-13, 1e-15);
        assert_close(e.J[2], Jz, 1e-13, 1e-15);
        assert_close(e.J[4], 1 + r, 1e-15, 0); // wy: both turn about y
        assert_close(e.jd[0], ax, 1e-12, 1e-15);
    }
    fm_topo_free(&t);
}

// a Panda-like arm with mimic fingers against the same robot with the
// fingers frozen: the arm's block of M, its gravity and h agree at the
// frozen opening; the finger DOF moves both fingers (M = m_l + m_r)
static void test_mimic_vs_frozen(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    fm_topo tm, tf;
    import_opts_ok(f, "gripper.urdf", &o, NULL, &tm);
    assert_int_equal(fm_topo_ndof(&tm), 3);
    fm_urdf_freeze fz = {"finger_joint1", 0.02};
    o.freeze = &fz;
    o.nfreeze = 1;
    notes n;
    import_opts_ok(f, "gripper.urdf", &o, &n, &tf);
    assert_int_equal(fm_topo_ndof(&tf), 2);
    assert_has(n.text, "note: joint 'finger_joint1' frozen at 0.02 "
                       "(--freeze)");
    assert_has(n.text, "note: joint 'finger_joint2' mimics frozen "
                       "'finger_joint1': frozen at 0.02");
    assert_true(yaml_has(f, "# frozen: joint 'finger_joint2' at 0.02"));
    uint64_t s = 11;
    for (int k = 0; k < 5; k++) {
        double q[3], qd[3] = {0, 0, 0};
        for (int i = 0; i < 2; i++) {
            q[i] = fm_test_rand(&s, -1.7, 1.7);
            qd[i] = fm_test_rand(&s, -2, 2);
        }
        q[2] = 0.02;
        eval em, ef;
        eval_at(&tm, q, qd, &em);
        eval_at(&tf, q, qd, &ef);
        for (int i = 0; i < 2; i++) {
            for (int j = 0; j < 2; j++)
                assert_close(em.M[3 * i + j], ef.M[2 * i + j], 1e-12, 1e-14);
            assert_close(em.g[i], ef.g[i], 1e-12, 1e-12);
            assert_close(em.h[i], ef.h[i], 1e-12, 1e-14);
        }
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 2; j++)
                assert_close(em.J[3 * i + j], ef.J[2 * i + j], 1e-12, 1e-14);
        assert_close(em.M[8], 0.2, 1e-14, 0);
    }
    fm_topo_free(&tm);
    fm_topo_free(&tf);
}

// --freeze welds a joint where its value puts it: any joint, a floating
// one at its origin; unknown joints and values are errors
static void test_freeze(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    fm_topo t;
    fm_urdf_freeze fz[2] = {{"rail", 0}, {"elbow", M_PI / 2}};
    o.freeze = fz;
    o.nfreeze = 2;
    import_opts_ok(f, "bad_floating.urdf", &o, NULL, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    int e = body_index(&t, "n_2nd_arm");
    assert_int_equal(t.body[e].joint, FM_JOINT_FIXED);
    // the elbow turns about y: rpy = (0, pi/2, 0)
    assert_close(t.body[e].origin_rpy[1], M_PI / 2, 1e-15, 0);
    assert_true(t.body[e].origin_rpy[0] == 0 && t.body[e].origin_rpy[2] == 0);
    assert_true(yaml_has(f, "# revolute joint frozen at 1.5708"));
    fm_topo_free(&t);

    fm_error err = {0};
    fz[0].joint = "nope";
    assert_int_equal(import_with(f, "tree.urdf", &o, NULL, &err), FM_BADINPUT);
    assert_has(err.msg, "--freeze nope: no joint 'nope' in the file");
    memset(&err, 0, sizeof err);
    fz[0].joint = "rail";
    fz[0].value = 1;
    assert_int_equal(import_with(f, "bad_floating.urdf", &o, NULL, &err), FM_BADINPUT);
    assert_has(err.msg, "bad_floating.urdf:27:1: --freeze rail: a floating "
                        "joint freezes at its origin (no value)");
    memset(&err, 0, sizeof err);
    fz[0].joint = "flange";
    assert_int_equal(import_with(f, "tree.urdf", &o, NULL, &err), FM_BADINPUT);
    assert_has(err.msg, "--freeze flange: joint 'flange' is fixed already");
    // a DOF that moves nothing imports once frozen
    fm_urdf_freeze jaw = {"jaw_joint", 0.01};
    o.freeze = &jaw;
    o.nfreeze = 1;
    import_opts_ok(f, "massless_jaw.urdf", &o, NULL, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    assert_close(t.body[1].origin_xyz[1], 0.01, 1e-15, 0);
    fm_topo_free(&t);
}

// a DOF that moves nothing is frozen where 0 is (its mimics with it),
// warned; --strict refuses it, naming the joint
static void test_massless_dof(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "massless_jaw.urdf", &o, &n, &t);
    assert_has(n.text, "massless_jaw.urdf:8:1: warning: joint 'jaw_joint' "
                       "moves no mass and no inertia (link 'jaw' and what "
                       "hangs from it have no <inertial> with a mass), so M "
                       "would be singular: frozen at 0");
    assert_int_equal(fm_topo_ndof(&t), 1);
    assert_int_equal(t.body[1].joint, FM_JOINT_FIXED);
    assert_true(yaml_has(f, "# frozen: joint 'jaw_joint' at 0 (it moves no "
                            "mass)"));
    fm_topo_free(&t);

    // a gripper: jaw within [0.01, 0.04] freezes at 0.01, its mimic at
    // -0.01; unless the jaw's collision box gives it a mass
    import_opts_ok(f, "partial_geometry.urdf", &o, &n, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    int l = body_index(&t, "left"), r = body_index(&t, "right");
    assert_int_equal(t.body[l].joint, FM_JOINT_FIXED);
    assert_int_equal(t.body[r].joint, FM_JOINT_FIXED);
    assert_close(t.body[l].origin_xyz[1], 0.01, 1e-15, 0);
    assert_close(t.body[r].origin_xyz[1], -0.01, 1e-15, 0);
    assert_has(n.text, "joint 'right_joint' mimics 'left_joint': frozen at "
                       "-0.01");
    assert_null(strstr(n.text, "estimated"));
    fm_topo_free(&t);
    o.geometry_all = 1;
    import_opts_ok(f, "partial_geometry.urdf", &o, &n, &t);
    assert_int_equal(fm_topo_ndof(&t), 2);
    l = body_index(&t, "left");
    assert_close(t.body[l].mass, 1000 * 0.01 * 0.02 * 0.05, 1e-14, 0);
    assert_has(n.text, "warning: link 'left' has no <inertial>: 0.01 kg");
    assert_true(t.body[body_index(&t, "right")].mimic);
    fm_topo_free(&t);

    // a spring the overlay asks for is not dropped silently
    fm_error err = {0};
    char ov[1024];
    snprintf(ov, sizeof ov, "%s", data("massless_overlay.yaml"));
    o.geometry_all = 0;
    o.overlay_path = ov;
    assert_int_equal(import_with(f, "massless_jaw.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "massless_jaw.urdf:8:1: joint 'jaw_joint' moves no "
                        "mass and no inertia");
    assert_has(err.msg, "M would be singular (the overlay makes it "
                        "flexible); weld it with --freeze jaw_joint");
    memset(&err, 0, sizeof err);
    o.overlay_path = NULL;
    o.inertia = FM_URDF_STRICT;
    assert_int_equal(import_with(f, "massless_jaw.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "massless_jaw.urdf:8:1: joint 'jaw_joint' moves no "
                        "mass and no inertia (link 'jaw' and what hangs "
                        "from it have no <inertial> with a mass): M would "
                        "be singular (--strict); weld it with --freeze "
                        "jaw_joint");
}

// positive definite, by Cholesky
static int spd(const double *M, int n)
{
    double a[64];
    memcpy(a, M, (size_t)(n * n) * sizeof *a);
    int info = 0;
    dpotrf_("L", &n, a, &n, &info);
    return info == 0;
}

// a kinematics-only file: each moving link's mass, CoM and inertia from
// its collision shapes (else visual), against the closed forms of a box,
// a cylinder turned along y, an STL bar, a sphere and an OBJ tetrahedron
// in millimetres; the root and a welded link get none
static void test_geometry_inertia(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "kinematic.urdf", &o, &n, &t);
    assert_has(n.text, "kinematic.urdf:6:1: warning: no moving link has an "
                       "<inertial> (the file describes the kinematics "
                       "only): 4 links get mass and inertia from their "
                       "geometry at a uniform 1000 kg/m^3");
    assert_has(n.text, "kinematic.urdf:34:1: warning: link 'wrist' has no "
                       "<inertial>: 0.2681 kg at (0, 0, 0.05) m, estimated "
                       "from its visual geometry (1 shape)");
    assert_true(yaml_has(f, "# no URDF inertial: estimated from its "
                            "collision geometry at 1000 kg/m^3"));
    const fm_body *ped = &t.body[body_index(&t, "pedestal")];
    assert_true(ped->mass == 0);

    // upper: a box 0.1 x 0.2 x 0.4 at z 0.2, a cylinder r 0.05, L 0.3
    // along y at z 0.4
    const fm_body *b = &t.body[body_index(&t, "upper")];
    double mb = 8, mc = 1000 * M_PI * 0.05 * 0.05 * 0.3, m = mb + mc;
    double c = (mb * 0.2 + mc * 0.4) / m;
    double par = mb * (0.2 - c) * (0.2 - c) + mc * (0.4 - c) * (0.4 - c);
    double cyl = mc * (3 * 0.05 * 0.05 + 0.3 * 0.3) / 12;
    assert_close(b->mass, m, 1e-14, 0);
    assert_close(b->com[2], c, 1e-14, 0);
    assert_true(b->com[0] == 0 && b->com[1] == 0);
    assert_close(b->inertia[0], mb * (0.04 + 0.16) / 12 + cyl + par, 1e-13,
                 0);
    assert_close(b->inertia[1], mb * (0.01 + 0.16) / 12 +
                                    mc * 0.05 * 0.05 / 2 + par, 1e-13, 0);
    assert_close(b->inertia[2], mb * (0.01 + 0.04) / 12 + cyl, 1e-13, 0);
    for (int k = 3; k < 6; k++)
        assert_true(b->inertia[k] == 0);

    // fore: the STL bar [0, 0.5] x [-0.05, 0.05]^2
    b = &t.body[body_index(&t, "fore")];
    assert_close(b->mass, 5, 1e-14, 0);
    assert_close(b->com[0], 0.25, 1e-14, 0);
    assert_close(b->inertia[0], 5 * 0.02 / 12, 1e-13, 0);
    assert_close(b->inertia[1], 5 * 0.26 / 12, 1e-13, 0);
    assert_close(b->inertia[2], 5 * 0.26 / 12, 1e-13, 0);

    // wrist: its visual sphere r 0.04 at z 0.05
    b = &t.body[body_index(&t, "wrist")];
    double ms = 1000 * 4 * M_PI * 0.04 * 0.04 * 0.04 / 3;
    assert_close(b->mass, ms, 1e-14, 0);
    assert_close(b->com[2], 0.05, 1e-14, 0);
    assert_close(b->inertia[0], 0.4 * ms * 0.04 * 0.04, 1e-13, 0);

    // hand: the tetrahedron 0, a e_x, a e_y, a e_z with a = 0.1 m; about
    // its CoM a/4 (1, 1, 1): Ixx = m (3/80) 2 a^2, Ixy = +m a^2 / 80
    b = &t.body[body_index(&t, "hand")];
    double mt = 1000 * 0.001 / 6;
    assert_close(b->mass, mt, 1e-13, 0);
    for (int i = 0; i < 3; i++) {
        assert_close(b->com[i], 0.025, 1e-13, 0);
        assert_close(b->inertia[i], mt * 3.0 / 80 * 0.02, 1e-12, 0);
        assert_close(b->inertia[3 + i], mt * 0.01 / 80, 1e-12, 0);
    }

    // M is positive definite
    eval e;
    double q[4] = {0.3, -0.7, 1.1, 0.2}, qd[4] = {0};
    eval_at(&t, q, qd, &e);
    assert_true(spd(e.M, 4));
    fm_topo_free(&t);

    assert_null(strstr(n.text, "millimetres"));

    // the density scales every mass
    o.density = 2700;
    import_opts_ok(f, "kinematic.urdf", &o, &n, &t);
    assert_close(t.body[body_index(&t, "fore")].mass, 13.5, 1e-14, 0);
    fm_topo_free(&t);

    // a mesh in millimetres without its scale: imported, warned about
    o.density = 0;
    import_opts_ok(f, "kinematic_mm.urdf", &o, &n, &t);
    assert_has(n.text, "kinematic_mm.urdf:6:1: warning: link 'arm': its "
                       "geometry holds 1.67e+05 m^3; is a mesh in "
                       "millimetres without scale=\"0.001 0.001 0.001\"?");
    fm_topo_free(&t);
}

// where meshes are looked for, and what a missing or unreadable one says
static void test_geometry_errors(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    fm_error err = {0};
    fm_topo t;
    assert_int_equal(import_with(f, "kinematic_mesh.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "kinematic_mesh.urdf:9:1: link 'arm' has no "
                        "<inertial>, and its mesh 'package://fm_elsewhere/"
                        "bar.stl' is not found (tried ");
    assert_has(err.msg, "give --package-path DIR (the directory holding the "
                        "package), or the link an <inertial>");
    // the package's directory itself, by --package-path or
    // ROS_PACKAGE_PATH, finds it
    char dir[1024];
    snprintf(dir, sizeof dir, "%s", data("fm_meshes/meshes"));
    const char *pp[1] = {dir};
    o.package_path = pp;
    o.npackage_path = 1;
    memset(&err, 0, sizeof err);
    // fm_elsewhere is not the directory's name: still not found
    assert_int_equal(import_with(f, "kinematic_mesh.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    o.npackage_path = 0;
    setenv("ROS_PACKAGE_PATH", "/nonexistent:", 1);
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "kinematic_mesh.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "/nonexistent/fm_elsewhere/bar.stl");
    unsetenv("ROS_PACKAGE_PATH");
    // the directory holding the package, or the package's own
    static const char *const where[] = {"pkgs", "pkgs/fm_elsewhere"};
    for (int i = 0; i < 2; i++) {
        snprintf(dir, sizeof dir, "%s", data(where[i]));
        o.package_path = pp;
        o.npackage_path = 1;
        import_opts_ok(f, "kinematic_mesh.urdf", &o, NULL, &t);
        assert_close(t.body[0].mass, 5, 1e-14, 0);
        fm_topo_free(&t);
    }

    // a mesh that bounds no solid, a format not read
    o.npackage_path = 0;
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "kinematic_badmesh.urdf", &o, NULL,
                                 &err), FM_BADINPUT);
    assert_has(err.msg, "kinematic_badmesh.urdf:7:1: link 'arm' has no "
                        "<inertial>, and its mesh gives none: ");
    assert_has(err.msg, "open_box.stl: the mesh is not closed");
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "kinematic_dae.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "link.dae: not an STL or OBJ mesh");

    // --strict estimates nothing
    o.inertia = FM_URDF_STRICT;
    memset(&err, 0, sizeof err);
    assert_int_equal(import_with(f, "kinematic.urdf", &o, NULL, &err),
                     FM_BADINPUT);
    assert_has(err.msg, "kinematic.urdf:6:1: no moving link has a mass (an "
                        "<inertial>), and --strict estimates none from "
                        "geometry");
}

// <limit> and <dynamics> through the model: the topology, the parameters,
// the generated header and fm_model
static void test_limits_dynamics(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    notes n;
    fm_topo t;
    import_opts_ok(f, "limits.urdf", &o, &n, &t);
    assert_has(n.text, "limits.urdf:21:1: warning: joint 'j3': <limit "
                       "lower=0 upper=0> is no range: no position limit "
                       "imported");
    assert_has(n.text, "limits.urdf:21:1: warning: joint 'j3': negative "
                       "velocity limit -1: not imported");
    const fm_body *b = t.body;
    // continuous: no position limit; j2 effort 0 is none; j3 effort only
    assert_int_equal(b[0].limits, FM_LIMIT_VEL | FM_LIMIT_EFFORT);
    assert_true(b[0].qd_max == 2.175 && b[0].tau_max == 87);
    assert_int_equal(b[1].limits, FM_LIMIT_POS | FM_LIMIT_VEL);
    assert_true(b[1].q_lo == -1.7628 && b[1].q_hi == 1.7628);
    assert_int_equal(b[2].limits, FM_LIMIT_EFFORT);
    assert_int_equal(b[3].limits, FM_LIMIT_POS | FM_LIMIT_VEL |
                                      FM_LIMIT_EFFORT);
    assert_true(b[3].q_lo == 0 && b[3].q_hi == 0.04);
    // damping and friction: parameters of their own kinds, in DOF order
    static const char *const pn[] = {"damping_l1", "friction_l1",
                                     "damping_l2", "friction_l4"};
    static const double pv[] = {0.5, 1.25, 0.1, 3};
    assert_int_equal(t.nparam, 4);
    for (int i = 0; i < 4; i++) {
        assert_string_equal(t.param[i].name, pn[i]);
        assert_true(t.param[i].value == pv[i]);
        assert_int_equal(t.param[i].kind, i == 1 || i == 3
                                              ? FM_PARAM_FRICTION
                                              : FM_PARAM_JOINT_DAMPING);
    }

    // the header: a table and the arrays
    fm_code c;
    fm_error err = {0};
    assert_int_equal(fm_generate(&t, 0, NULL, &c, &err), 0);
    assert_has(c.h_src, " * joint limits (rad or m, rad/s or m/s, N.m or N;");
    assert_has(c.h_src, "q[1]   l2                    -1.7628       "
                        "1.7628        2.175            -");
    assert_has(c.h_src, "extern const double limits_q_lo[], limits_q_hi[], "
                        "limits_qd_max[], limits_tau_max[];");
    assert_has(c.c_src, "const double limits_q_lo[4] = {-DBL_MAX, -1.7628, "
                        "-DBL_MAX, 0};");
    assert_has(c.c_src, "const double limits_tau_max[4] = {87, DBL_MAX, 12, "
                        "20};");
    assert_has(c.h_src, "damping_l1       = 0.5 (joint damping, not in the "
                        "kernels)");
    fm_code_free(&c);

    // fm_model: infinite where there is none
    fm_load_opts lo = {0};
    lo.backend = FM_BACKEND_TCC;
    fm_model *m = fm_model_build(&t, &lo, NULL, &err);
    if (!m) {
        print_error("%s\n", err.msg);
        fail();
    }
    assert_true(m->q_lo[0] == -INFINITY && m->q_hi[0] == INFINITY);
    assert_true(m->qd_max[0] == 2.175 && m->tau_max[0] == 87);
    assert_true(m->q_lo[1] == -1.7628 && m->tau_max[1] == INFINITY);
    assert_true(m->qd_max[2] == INFINITY && m->tau_max[2] == 12);
    assert_true(m->q_hi[3] == 0.04);
    fm_model_free(m);
    fm_topo_free(&t);
}

// a failing check keeps the previous output; the check sees the whole file
static int refuse(void *ctx, const char *yaml, fm_error *err)
{
    int *seen = ctx;
    fm_topo t;
    *seen = fm_topo_read_yaml(yaml, &t, err) == 0;
    if (*seen)
        fm_topo_free(&t);
    fm_error_set(err, FM_BADINPUT, "refused by the check");
    return -1;
}

static void test_check_keeps_output(void **state)
{
    fx *f = *state;
    FILE *o = fopen(f->out, "w");
    fputs("previous\n", o);
    fclose(o);
    int seen = 0;
    fm_urdf_opts opts = {0};
    opts.check = refuse;
    opts.check_ctx = &seen;
    fm_error err = {0};
    assert_int_equal(import_with(f, "tree.urdf", &opts, NULL, &err), FM_BADINPUT);
    assert_true(seen);
    assert_string_equal(err.msg, "refused by the check");
    char buf[64] = "";
    o = fopen(f->out, "r");
    assert_non_null(fgets(buf, sizeof buf, o));
    fclose(o);
    assert_string_equal(buf, "previous\n");
}

// a .xacro file is named as such before anything is read
static void test_xacro_file(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    fm_error err = {0};
    assert_int_equal(import_with(f, "robot.urdf.xacro", &o, NULL, &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_has(err.msg, "robot.urdf.xacro: a .xacro file is xacro, not URDF: "
                        "expand it first: xacro ROBOT.urdf.xacro > "
                        "ROBOT.urdf (xacro is part of ROS; without ROS: pip "
                        "install xacro)");
}

// the rigid model freezes a spring at zero and its mimic at its offset
static void test_mimic_rigid(void **state)
{
    fx *f = *state;
    fm_urdf_opts o = {0};
    char ov[1024];
    snprintf(ov, sizeof ov, "%s", data("gear_overlay.yaml"));
    o.overlay_path = ov;
    fm_topo t, r;
    import_opts_ok(f, "gear.urdf", &o, NULL, &t);
    assert_int_equal(fm_topo_ndof(&t), 1);
    assert_false(t.body[0].actuated);
    fm_error err = {0};
    assert_int_equal(fm_topo_rigid(&t, &r, &err), 0);
    assert_int_equal(fm_topo_ndof(&r), 0);
    assert_int_equal(r.body[1].joint, FM_JOINT_FIXED);
    assert_false(r.body[1].mimic);
    assert_close(r.body[1].origin_rpy[1], 0.3, 1e-15, 0); // about y
    fm_topo_free(&r);
    fm_topo_free(&t);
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
        cmocka_unit_test_setup_teardown(test_names, setup, teardown),
        cmocka_unit_test_setup_teardown(test_no_name, setup, teardown),
        cmocka_unit_test_setup_teardown(test_inertia_policies, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_welded_inertial, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_noise_inertia, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mimic_gear, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mimic_vs_frozen, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_freeze, setup, teardown),
        cmocka_unit_test_setup_teardown(test_massless_dof, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_geometry_inertia, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_geometry_errors, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_limits_dynamics, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_check_keeps_output, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_xacro_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_mimic_rigid, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
