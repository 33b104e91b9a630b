/* test_yamlin.c: the strict YAML layer: every error class with its exact
 * file:line:col, the number grammar, and the typed accessors. */
#include "base/ident.h"
#include "fmtest.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/yamlin.h"
#include "generator/topo.h"

//---- fixtures ----

typedef struct fx {
    char dir[256];
    char path[512];
    fm_ydoc doc;
    fm_error err;
} fx;

static int setup(void **state)
{
    fx *f = calloc(1, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "%s", fm_test_tmpdir());
    snprintf(f->path, sizeof f->path, "%s/t.yaml", f->dir);
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fx *f = *state;
    fm_ydoc_free(&f->doc);
    unlink(f->path);
    rmdir(f->dir);
    free(f);
    return 0;
}

// write text as the test document and load it; returns fm_ydoc_load's code
static int load(fx *f, const char *text)
{
    fm_ydoc_free(&f->doc);
    memset(&f->err, 0, sizeof f->err);
    FILE *o = fopen(f->path, "wb");
    assert_non_null(o);
    fputs(text, o);
    fclose(o);
    return fm_ydoc_load(&f->doc, f->path, &f->err);
}

// err holds "PATH:where" followed by what (a substring of the rest)
static void expect_msg(fx *f, const char *where, const char *what)
{
    char head[700];
    snprintf(head, sizeof head, "%s:%s: ", f->path, where);
    if (f->err.code != FM_BADINPUT || strncmp(f->err.msg, head,
                                              strlen(head)) != 0 ||
        !strstr(f->err.msg + strlen(head), what)) {
        print_error("expected \"%s%s\", got code %d \"%s\"\n", head, what,
                    f->err.code, f->err.msg);
        fail();
    }
}

static void expect_load_error(fx *f, const char *text, const char *where,
                              const char *what)
{
    assert_int_equal(load(f, text), FM_BADINPUT);
    expect_msg(f, where, what);
    assert_null(fm_ydoc_root(&f->doc));
}

//---- loading ----

static void test_load_ok(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: 1\nb: [1, 2, 3]\nc: {x: 1}\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    assert_true(fm_yis_map(r));
    assert_int_equal(fm_ymap_len(r), 3);
    assert_int_equal(fm_yseq_len(fm_ymap_get(&f->doc, r, "b")), 3);
    assert_null(fm_ymap_get(&f->doc, r, "d"));
    yaml_node_t *c = fm_ymap_get(&f->doc, r, "c");
    assert_int_equal(fm_yline(c), 3);
    assert_int_equal(fm_ycol(c), 4);
    assert_null(fm_yseq_at(&f->doc, fm_ymap_get(&f->doc, r, "b"), 3));
    assert_null(fm_ymap_key_at(&f->doc, r, -1));
}

static void test_missing_file(void **state)
{
    fx *f = *state;
    fm_ydoc d;
    fm_error err = {0};
    assert_int_equal(fm_ydoc_load(&d, "/nonexistent/x.yaml", &err), FM_BADINPUT);
    assert_int_equal(err.code, FM_BADINPUT);
    assert_non_null(strstr(err.msg, "/nonexistent/x.yaml: cannot open"));
    fm_ydoc_free(&d); // safe after a failed load
    (void)f;
}

static void test_syntax_errors(void **state)
{
    fx *f = *state;
    // an unclosed flow sequence: found where the next key starts
    expect_load_error(f, "a: [1, 2\nb: 3\n", "2:2",
                      "did not find expected ',' or ']'");
    // bad indentation: a key deeper than its mapping
    expect_load_error(f, "a: 1\n  b: 2\n", "2:4",
                      "mapping values are not allowed in this context");
    // a tab where indentation is expected
    expect_load_error(f, "a:\n\t- 1\n", "2:1", "found character that cannot"
                      " start any token");
    // undefined alias
    expect_load_error(f, "a: *nope\n", "1:4", "found undefined alias");
}

static void test_empty_document(void **state)
{
    fx *f = *state;
    expect_load_error(f, "", "1:1", "empty document");
    expect_load_error(f, "# nothing but a comment\n\n", "1:1",
                      "empty document");
}

static void test_second_document(void **state)
{
    fx *f = *state;
    expect_load_error(f, "a: 1\n---\nb: 2\n", "3:1", "a second YAML document");
}

static void test_duplicate_keys(void **state)
{
    fx *f = *state;
    expect_load_error(f, "a: 1\nb: 2\na: 3\n", "3:1",
                      "duplicate key 'a' (first at line 1, column 1)");
    // nested, in a flow mapping inside a list
    expect_load_error(f, "top:\n  list:\n    - {x: 1, y: 2, x: 3}\n", "3:20",
                      "duplicate key 'x' (first at line 3, column 8)");
    // deep in block style
    expect_load_error(f, "a:\n  b:\n    c: 1\n    d: 2\n    c: 3\n", "5:5",
                      "duplicate key 'c'");
    // not a plain key
    expect_load_error(f, "? [1, 2]\n: 3\n", "1:3", "a mapping key must be");
}

static void test_aliases_do_not_loop(void **state)
{
    fx *f = *state;
    // a self-referencing alias: the document loads (libyaml permits it) or
    // fails cleanly; either way no walk may recurse forever
    int rc = load(f, "a: &x [1, *x]\nb: *x\n");
    if (rc == 0)
        assert_true(fm_yis_seq(fm_ymap_get(&f->doc, fm_ydoc_root(&f->doc),
                                           "b")));
    else
        assert_int_equal(f->err.code, FM_BADINPUT);
    // shared duplicate-key mapping reached twice: reported once, at its key
    expect_load_error(f, "a: &m {k: 1, k: 2}\nb: *m\nc: *m\n", "1:14",
                      "duplicate key 'k'");
}

// inputs that would make libyaml or a naive check slow: refused or fast
static void test_pathological(void **state)
{
    fx *f = *state;
    // flow nesting: libyaml's scanner is quadratic in it
    char *deep = malloc(2 * 300 + 16);
    strcpy(deep, "a: ");
    memset(deep + 3, '[', 300);
    memset(deep + 303, ']', 300);
    strcpy(deep + 603, "\n");
    expect_load_error(f, deep, "1:260", "nesting deeper than 256 levels");
    // 256 levels are fine
    memset(deep + 3, '[', 256);
    memset(deep + 259, ']', 256);
    strcpy(deep + 515, "\n");
    assert_int_equal(load(f, deep), 0);
    free(deep);
    // many keys: duplicates found by sorting; the earliest repeat wins
    size_t cap = 20000 * 16;
    char *many = malloc(cap), *p = many;
    for (int i = 0; i < 20000; i++)
        p += sprintf(p, "k%d: %d\n", i, i);
    strcpy(p, "k7: 0\nk3: 0\n");
    expect_load_error(f, many, "20001:1",
                      "duplicate key 'k7' (first at line 8, column 1)");
    p[0] = 'x';                    // "x7: 0": only k3 repeats now
    expect_load_error(f, many, "20002:1", "duplicate key 'k3' (first at "
                      "line 4, column 1)");
    free(many);
    // not UTF-8
    expect_load_error(f, "a: \xff\xfe\n", "1:1", "invalid leading UTF-8");
}

//---- mappings ----

static void test_map_check_and_need(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "body:\n  name: b1\n  mas: 3\n"), 0);
    yaml_node_t *b = fm_ymap_get(&f->doc, fm_ydoc_root(&f->doc), "body");
    static const char *const keys[] = {"name", "mass", NULL};
    assert_int_equal(fm_ymap_check(&f->doc, b, keys, &f->err), FM_BADINPUT);
    expect_msg(f, "3:3", "unknown key 'mas' (expected one of: name, mass)");

    memset(&f->err, 0, sizeof f->err);
    assert_null(fm_ymap_need(&f->doc, b, "mass", &f->err));
    expect_msg(f, "2:3", "missing 'mass'");

    memset(&f->err, 0, sizeof f->err);
    yaml_node_t *name = fm_ymap_need(&f->doc, b, "name", &f->err);
    assert_non_null(name);
    assert_null(fm_ymap_need(&f->doc, name, "x", &f->err));
    expect_msg(f, "2:9", "expected a mapping with 'x', got a scalar");

    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_ymap_check(&f->doc, name, keys, &f->err), FM_BADINPUT);
    expect_msg(f, "2:9", "expected a mapping, got a scalar");
}

//---- numbers ----

// the number in scalar `text`, through fm_ynum
static int num(fx *f, const char *text, double *v)
{
    char buf[256];
    snprintf(buf, sizeof buf, "v: %s\n", text);
    assert_int_equal(load(f, buf), 0);
    yaml_node_t *n = fm_ymap_get(&f->doc, fm_ydoc_root(&f->doc), "v");
    return fm_ynum(&f->doc, n, v, &f->err);
}

static void test_numbers_ok(void **state)
{
    fx *f = *state;
    static const struct { const char *s; double v; } ok[] = {
        {"1", 1}, {"-2.5e3", -2500}, {"+7", 7}, {".5", 0.5}, {"5.", 5},
        {"1E-3", 1e-3}, {"3e+2", 300}, {"0", 0}, {"-0.0", 0},
        {"-pi/2", -M_PI / 2}, {"2*pi", 2 * M_PI}, {"pi", M_PI},
        {"(1 + 2) * 3", 9}, {"1 - 2 - 3", -4}, {"8 / 2 / 2", 2},
        {"1 + 2 * 3", 7}, {"-(pi - 1)", 1 - M_PI}, {"--1", 1},
        {"2 * -3", -6}, {"1e-400", 0}, {"1.7976931348623157e308",
                                        1.7976931348623157e308},
        {"0.1", 0.1}, {"123456789.125", 123456789.125},
    };
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        double v = NAN;
        if (num(f, ok[i].s, &v) != 0) {
            print_error("'%s': %s\n", ok[i].s, f->err.msg);
            fail();
        }
        assert_close(v, ok[i].v, 1e-15, 1e-300);
    }
    // a literal is exactly strtod's value, not an approximation
    double v;
    assert_int_equal(num(f, "0.1", &v), 0);
    assert_true(v == 0.1);
}

static void test_numbers_bad(void **state)
{
    fx *f = *state;
    static const struct { const char *s, *why; } bad[] = {
        {"nan", "not a number"}, {".nan", "not a number"},
        {"inf", "not a number"}, {".inf", "not a number"},
        {"-.inf", "not a number"}, {"0x10", "unexpected text"},
        {"1.2.3", "unexpected text"}, {"1e", "exponent without digits"},
        {"1e999", "out of range"}, {"-1e999", "out of range"},
        {"1e308*10", "result out of range"}, {"1/0", "division by zero"},
        {"1/(pi-pi)", "division by zero"}, {"pi2", "not a number"},
        {"3 4", "unexpected text"}, {"1 +", "missing operand"},
        {"(1", "missing ')'"}, {"1)", "unexpected text"},
        {"abc", "not a number"}, {"1_000", "unexpected text"},
        {"1,5", "unexpected text"}, {"2^3", "unexpected text"},
        {"e5", "not a number"}, {".", "not a number"},
        {"((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((("
         "((1))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))"
         "))", "nested too deeply"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        double v = 42;
        assert_int_equal(num(f, bad[i].s, &v), FM_BADINPUT);
        char what[160];
        snprintf(what, sizeof what, "bad number '%.60s", bad[i].s);
        expect_msg(f, "1:4", what);
        if (!strstr(f->err.msg, bad[i].why)) {
            print_error("'%s': expected \"%s\" in \"%s\"\n", bad[i].s,
                        bad[i].why, f->err.msg);
            fail();
        }
        assert_true(v == 42); // untouched on error
    }
}

static void test_numbers_wrong_type(void **state)
{
    fx *f = *state;
    double v;
    assert_int_equal(num(f, "'3'", &v), FM_BADINPUT);
    expect_msg(f, "1:4", "expected a number, got the quoted string '3'");
    assert_int_equal(num(f, "\"3\"", &v), FM_BADINPUT);
    expect_msg(f, "1:4", "quoted string");
    assert_int_equal(num(f, "[3]", &v), FM_BADINPUT);
    expect_msg(f, "1:4", "expected a number, got a list");
    assert_int_equal(num(f, "{a: 3}", &v), FM_BADINPUT);
    expect_msg(f, "1:4", "expected a number, got a mapping");
    assert_int_equal(num(f, "", &v), FM_BADINPUT);
    expect_msg(f, "1:3", "expected a number, got an empty value");
    assert_int_equal(num(f, "~", &v), FM_BADINPUT);
    expect_msg(f, "1:4", "bad number '~'");
}

static void test_num_range(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: 5\nb: -1e-9\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    double v;
    assert_int_equal(fm_ynum_range(&f->doc, fm_ymap_get(&f->doc, r, "a"), 0,
                                   5, &v, &f->err), 0);
    assert_true(v == 5);
    assert_int_equal(fm_ynum_range(&f->doc, fm_ymap_get(&f->doc, r, "b"), 0,
                                   5, &v, &f->err), FM_BADINPUT);
    expect_msg(f, "2:4", "out of range [0, 5]");
}

static void test_int(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: 12\nb: -3\nc: 1.5\nd: 99999999999999999999"
                             "\ne: 11\nf: '4'\ng: +\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    long v;
    assert_int_equal(fm_yint(&f->doc, fm_ymap_get(&f->doc, r, "a"), 0, 100,
                             &v, &f->err), 0);
    assert_int_equal(v, 12);
    assert_int_equal(fm_yint(&f->doc, fm_ymap_get(&f->doc, r, "b"), -5, 5,
                             &v, &f->err), 0);
    assert_int_equal(v, -3);
    static const struct { const char *key, *where, *what; } bad[] = {
        {"c", "3:4", "expected an integer, got '1.5'"},
        {"d", "4:4", "out of range"},
        {"e", "5:4", "integer '11' is out of range [0, 10]"},
        {"f", "6:4", "quoted string"},
        {"g", "7:4", "expected an integer, got '+'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        memset(&f->err, 0, sizeof f->err);
        assert_int_equal(fm_yint(&f->doc, fm_ymap_get(&f->doc, r, bad[i].key),
                                 0, 10, &v, &f->err), FM_BADINPUT);
        expect_msg(f, bad[i].where, bad[i].what);
    }
}

static void test_vec(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: [1, -pi, 3]\nb: [1, 2]\nc: 3\n"
                             "d: [1, x, 3]\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    double v[3];
    assert_int_equal(fm_yvec(&f->doc, fm_ymap_get(&f->doc, r, "a"), v, 3,
                             &f->err), 0);
    assert_true(v[0] == 1 && v[1] == -M_PI && v[2] == 3);
    assert_int_equal(fm_yvec(&f->doc, fm_ymap_get(&f->doc, r, "b"), v, 3,
                             &f->err), FM_BADINPUT);
    expect_msg(f, "2:4", "expected a list of 3 numbers, got 2");
    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_yvec(&f->doc, fm_ymap_get(&f->doc, r, "c"), v, 3,
                             &f->err), FM_BADINPUT);
    expect_msg(f, "3:4", "expected a list of 3 numbers, got a scalar");
    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_yvec(&f->doc, fm_ymap_get(&f->doc, r, "d"), v, 3,
                             &f->err), FM_BADINPUT);
    expect_msg(f, "4:8", "bad number 'x'");
}

//---- strings ----

static void test_bool(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: true\nb: False\nc: yes\nd: 'true'\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    int v = -1;
    assert_int_equal(fm_ybool(&f->doc, fm_ymap_get(&f->doc, r, "a"), &v,
                              &f->err), 0);
    assert_int_equal(v, 1);
    assert_int_equal(fm_ybool(&f->doc, fm_ymap_get(&f->doc, r, "b"), &v,
                              &f->err), 0);
    assert_int_equal(v, 0);
    assert_int_equal(fm_ybool(&f->doc, fm_ymap_get(&f->doc, r, "c"), &v,
                              &f->err), FM_BADINPUT);
    expect_msg(f, "3:4", "expected true or false, got 'yes'");
    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_ybool(&f->doc, fm_ymap_get(&f->doc, r, "d"), &v,
                              &f->err), FM_BADINPUT);
    expect_msg(f, "4:4", "quoted string");
}

static void test_str_ident_enum(void **state)
{
    fx *f = *state;
    assert_int_equal(load(f, "a: hello world\nb: 'x'\nc: 2x\nd: for\n"
                             "e: fm_x\nf: link_2\ng: [1]\nh: rotary\n"
                             "i: q\n"), 0);
    yaml_node_t *r = fm_ydoc_root(&f->doc);
    char buf[8];
    assert_int_equal(fm_ystr(&f->doc, fm_ymap_get(&f->doc, r, "a"), buf,
                             sizeof buf, &f->err), FM_BADINPUT);
    expect_msg(f, "1:4", "string 'hello world' is too long (at most 7");
    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_ystr(&f->doc, fm_ymap_get(&f->doc, r, "b"), buf,
                             sizeof buf, &f->err), 0);
    assert_string_equal(buf, "x");
    assert_int_equal(fm_ystr(&f->doc, fm_ymap_get(&f->doc, r, "g"), buf,
                             sizeof buf, &f->err), FM_BADINPUT);
    expect_msg(f, "7:4", "expected a string, got a list");

    static const struct { const char *key, *where; } badid[] = {
        {"c", "3:4"}, {"d", "4:4"}, {"e", "5:4"}, {"i", "9:4"},
    };
    char id[FM_NAME_MAX];
    for (size_t i = 0; i < sizeof badid / sizeof badid[0]; i++) {
        memset(&f->err, 0, sizeof f->err);
        assert_int_equal(fm_yident(&f->doc, fm_ymap_get(&f->doc, r,
                                                        badid[i].key),
                                   id, sizeof id, &f->err), FM_BADINPUT);
        expect_msg(f, badid[i].where, "invalid name");
    }
    memset(&f->err, 0, sizeof f->err);
    assert_int_equal(fm_yident(&f->doc, fm_ymap_get(&f->doc, r, "f"), id,
                               sizeof id, &f->err), 0);
    assert_string_equal(id, "link_2");

    static const char *const kinds[] = {"revolute", "prismatic", "fixed",
                                        NULL};
    int k = -1;
    assert_int_equal(fm_yenum(&f->doc, fm_ymap_get(&f->doc, r, "h"), kinds,
                              &k, &f->err), FM_BADINPUT);
    expect_msg(f, "8:4", "unknown value 'rotary' (expected one of: revolute,"
               " prismatic, fixed)");
    assert_int_equal(load(f, "t: fixed\n"), 0);
    assert_int_equal(fm_yenum(&f->doc, fm_ymap_get(&f->doc,
                                                   fm_ydoc_root(&f->doc), "t"),
                              kinds, &k, &f->err), 0);
    assert_int_equal(k, 2);
}

static void test_ident_ok(void **state)
{
    (void)state;
    static const char *const good[] = {"a", "link1", "_x", "L_2", "q1",
                                       "qdd", "pi", "spindle_mass", NULL};
    static const char *const bad[] = {"", "1a", "a-b", "a b", "int", "while",
                                      "q", "qd", "p", "out", "w", "sin",
                                      "sqrt", "fm_q", "FM_X", "__x", "_X",
                                      "é", NULL};
    for (int i = 0; good[i]; i++)
        assert_true(fm_ident_ok(good[i]));
    for (int i = 0; bad[i]; i++)
        if (fm_ident_ok(bad[i])) {
            print_error("'%s' accepted\n", bad[i]);
            fail();
        }
    char longname[FM_NAME_MAX + 1];
    memset(longname, 'a', FM_NAME_MAX);
    longname[FM_NAME_MAX] = 0;
    assert_false(fm_ident_ok(longname));
    longname[FM_NAME_MAX - 1] = 0;
    assert_true(fm_ident_ok(longname));
    assert_false(fm_ident_ok(NULL));
}

static void test_path_rel(void **state)
{
    (void)state;
    fm_ydoc d;
    memset(&d, 0, sizeof d);
    char buf[64];
    strcpy(d.path, "jobs/a/job.yaml");
    assert_int_equal(fm_ypath_rel(&d, "steel.yaml", buf, sizeof buf), 0);
    assert_string_equal(buf, "jobs/a/steel.yaml");
    assert_int_equal(fm_ypath_rel(&d, "/abs/m.yaml", buf, sizeof buf), 0);
    assert_string_equal(buf, "/abs/m.yaml");
    strcpy(d.path, "job.yaml");
    assert_int_equal(fm_ypath_rel(&d, "m.yaml", buf, sizeof buf), 0);
    assert_string_equal(buf, "m.yaml");
    strcpy(d.path, "/x/job.yaml");
    assert_int_equal(fm_ypath_rel(&d, "../m.yaml", buf, sizeof buf), 0);
    assert_string_equal(buf, "/x/../m.yaml");
    assert_int_equal(fm_ypath_rel(&d, "a-very-long-name-that-does-not-fit-"
                                  "in-sixty-four-characters.yaml", buf,
                                  sizeof buf), FM_BADINPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_load_ok, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_syntax_errors, setup, teardown),
        cmocka_unit_test_setup_teardown(test_empty_document, setup, teardown),
        cmocka_unit_test_setup_teardown(test_second_document, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_duplicate_keys, setup, teardown),
        cmocka_unit_test_setup_teardown(test_aliases_do_not_loop, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_pathological, setup, teardown),
        cmocka_unit_test_setup_teardown(test_map_check_and_need, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_numbers_ok, setup, teardown),
        cmocka_unit_test_setup_teardown(test_numbers_bad, setup, teardown),
        cmocka_unit_test_setup_teardown(test_numbers_wrong_type, setup,
                                        teardown),
        cmocka_unit_test_setup_teardown(test_num_range, setup, teardown),
        cmocka_unit_test_setup_teardown(test_int, setup, teardown),
        cmocka_unit_test_setup_teardown(test_vec, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bool, setup, teardown),
        cmocka_unit_test_setup_teardown(test_str_ident_enum, setup, teardown),
        cmocka_unit_test(test_ident_ok),
        cmocka_unit_test(test_path_rel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
