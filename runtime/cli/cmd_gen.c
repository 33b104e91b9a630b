/* cmd_gen.c: `flexmill gen MODEL.yaml [-o DIR] [--max-stmts N]` writes the
 * generated C of the flexible and the rigid model */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli/cli.h"
#include "generator/emit.h"
#include "base/out.h"
#include "generator/topo.h"

// the --help text
static void usage(FILE *f)
{
    fprintf(f,
        "usage: flexmill gen MODEL.yaml [-o DIR] [--max-stmts N]\n\n"
        "Generate the C dynamics of a robot model: DIR/NAME.c and NAME.h for\n"
        "the flexible model (every DOF), DIR/NAME_rigid.c and NAME_rigid.h\n"
        "for the rigid one (unactuated DOFs frozen at zero).  The files only\n"
        "need <math.h>; see docs/generated-code.md.\n\n"
        "options:\n"
        "  -o DIR          output directory (default: .), created if needed\n"
        "  --max-stmts N   statements per chunk function (default 200)\n"
        "  -h, --help      this help\n\n"
        "Op counts and timings go to stderr.\n"
        "exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

// seconds on a monotonic clock
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// write text to dir/name atomically
static int write_file(const char *dir, const char *name, const char *text,
                      fm_error *err)
{
    char path[1024];
    if (fm_path_join(path, sizeof path, dir, name)) {
        fm_error_set(err, FM_FAIL, "%s/%s: path too long", dir, name);
        return FM_FAIL;
    }
    fm_out o;
    FILE *f = fm_out_open(&o, path, err);
    if (!f)
        return FM_FAIL;
    fputs(text, f);
    return fm_out_commit(&o, err) ? FM_FAIL : FM_OK;
}

// one row of the op-count table on stderr
static void put_row(const char *name, int entries, int nstmt, int nchunk,
                    const fm_ops *o)
{
    fprintf(stderr, "  %-10s %7d %6d %6d %7ld %7ld %5ld %5ld %5ld\n", name,
            entries, nstmt, nchunk, o->add, o->mul, o->div, o->trig,
            o->other);
}

// generate one variant and write its two files
static int gen_variant(const fm_topo *t, int rigid, const fm_emit_opts *opts,
                       const char *dir, fm_error *err)
{
    fm_code c;
    double t0 = now();
    if (fm_generate(t, rigid, opts, &c, err)) {
        fm_code_free(&c);
        return FM_FAIL;
    }
    double t1 = now();
    char name[FM_NAME_MAX + 16];
    int rc = FM_OK;
    snprintf(name, sizeof name, "%s.c", c.prefix);
    rc = write_file(dir, name, c.c_src, err);
    snprintf(name, sizeof name, "%s.h", c.prefix);
    if (!rc)
        rc = write_file(dir, name, c.h_src, err);
    if (!rc) {
        fprintf(stderr, "%s: %d DOFs, generated in %.3f s, %zu bytes of C, "
                        "work array %d\n", c.prefix, c.ndof, t1 - t0,
                strlen(c.c_src), c.nwork);
        fprintf(stderr, "  %-10s %7s %6s %6s %7s %7s %5s %5s %5s\n", "function",
                "entries", "stmts", "chunks", "add", "mul", "div", "trig",
                "other");
        for (int k = 0; k < FM_NQUANT; k++)
            put_row(fm_quantity_name[k], c.nout[k], c.nstmt[k], c.nchunk[k],
                    &c.ops[k]);
        // the fused and O(n) kernels (docs/generated-code.md)
        for (int k = 0; k < FM_NEXTRA; k++)
            if (c.extra[k].present)
                put_row(fm_extra_name[k], c.extra[k].nout, c.extra[k].nstmt,
                        c.extra[k].nchunk, &c.extra[k].ops);
    }
    fm_code_free(&c);
    return rc;
}

// flexmill gen: parse arguments, read the model, write both variants
int cmd_gen(int argc, char **argv)
{
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return FM_OK;
    }
    const char *model = NULL, *dir = ".";
    fm_emit_opts opts = {0};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-o")) {
            if (++i >= argc)
                return cli_usage_error("gen", "-o needs a directory");
            dir = argv[i];
        } else if (!strcmp(argv[i], "--max-stmts")) {
            if (++i >= argc)
                return cli_usage_error("gen", "--max-stmts needs a number");
            char *end;
            errno = 0;
            long n = strtol(argv[i], &end, 10);
            if (*end || end == argv[i] || errno || n < 1 || n > 1000000)
                return cli_usage_error("gen", "--max-stmts: '%s' is not a "
                                       "number from 1 to 1000000", argv[i]);
            opts.max_stmts = (int)n;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_usage_error("gen", "unknown option '%s'", argv[i]);
        } else if (model) {
            return cli_usage_error("gen", "one model at a time ('%s' and '%s')",
                                   model, argv[i]);
        } else {
            model = argv[i];
        }
    }
    if (!model)
        return cli_usage_error("gen", "no model given");

    fm_error err = {0};
    fm_topo t;
    memset(&t, 0, sizeof t);
    char shipped[1200];
    model = cli_shipped(model, "models", shipped, sizeof shipped);
    if (fm_topo_read_yaml(model, &t, &err))
        return cli_report(&err);
    int rc = fm_mkdir_p(dir, &err);
    for (int rigid = 0; rc == FM_OK && rigid < 2; rigid++)
        rc = gen_variant(&t, rigid, &opts, dir, &err);
    fm_topo_free(&t);
    return rc ? cli_report(&err) : FM_OK;
}
