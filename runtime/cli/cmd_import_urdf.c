/* cmd_import_urdf.c: `flexmill import-urdf ROBOT.urdf [--tcp LINK]
 * [--overlay FILE] [--freeze JOINT[=V]]... [--fix-inertia | --strict]
 * [--density RHO] [--package-path DIR]... [--inertia-from-geometry]
 * [--no-check] -o MODEL.yaml` converts a URDF robot into a YAML model,
 * says what it changed, and checks that the model's M is positive
 * definite at a few random states before the model replaces the output */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/lapack.h"
#include "cli/cli.h"
#include "generator/topo.h"
#include "load/load.h"

// LAPACK: eigenvalues and vectors of a symmetric matrix
void dsyev_(const char *jobz, const char *uplo, const int *n, double *a,
            const int *lda, double *w, double *work, const int *lwork,
            int *info);

#define MAX_FREEZE 256
#define MAX_PACKAGE_PATH 64
#define NSTATES 5 /* q = 0, then random states within the limits */

static void usage(FILE *f)
{
    fprintf(f,
        "usage: flexmill import-urdf ROBOT.urdf [options] -o MODEL.yaml\n\n"
        "Convert a URDF robot into a flexmill YAML model (docs/model-format.md"
        ",\n\"URDF import\").  revolute, continuous, prismatic and fixed joints"
        " are\nimported, mimic joints follow their leader; the root link (the "
        "one that\nis no joint's child) becomes the fixed base.  Bodies keep the"
        " URDF link\nnames where they are valid names; others are renamed "
        "('-' and '.' become\n'_', 'base' becomes 'base_', two links that "
        "would clash get _2, ...).\nEvery rename, default and warning is "
        "printed on stderr and kept as a\ncomment in the YAML.  The model is "
        "compiled (libtcc) and its M checked\npositive definite at %d states "
        "before it replaces MODEL.yaml.\n\n"
        "options:\n"
        "  -o FILE         the YAML model to write (required)\n"
        "  --tcp LINK      the link carrying the TCP (default: the last moving "
        "link\n"
        "                  in depth-first order, the tip of a chain)\n"
        "  --overlay FILE  YAML marking joints flexible, per URDF joint "
        "name:\n"
        "                    j2: {unactuated: {k: 1e5, d: 100}}\n"
        "                    j3: {triaxial: {kz: .., kx: .., ky: .., dz: .., "
        "dx: .., dy: ..},\n"
        "                         armature: 2}\n"
        "                    j4: {torsional: {k: .., d: ..}}\n"
        "  --freeze JOINT[=V]  weld a joint at V (rad or m, default 0), e.g. "
        "a\n"
        "                  gripper's fingers, a floating base (at its "
        "origin);\n"
        "                  repeatable.  Its mimics freeze too.  A DOF that "
        "moves no\n"
        "                  mass is frozen at 0 (or its nearest limit) "
        "anyway, with\n"
        "                  a warning\n"
        "  --fix-inertia   correct inertias that are not physical: moments "
        "below\n"
        "                  zero by rounding become 0, a largest moment above "
        "the\n"
        "                  sum of the other two comes down to it (default: "
        "keep\n"
        "                  them as the file has them, with a warning)\n"
        "  --strict        refuse any inertia that is not positive definite "
        "and\n"
        "                  physical, a DOF that moves no mass, and estimate "
        "no\n"
        "                  inertia from geometry (the importer's former "
        "rule)\n"
        "  --density RHO   kg/m^3 of the solids that give links without an\n"
        "                  <inertial> one (default 1000, as MuJoCo).  They "
        "are\n"
        "                  estimated when no moving link has an <inertial> "
        "(a\n"
        "                  kinematics-only file), from each link's "
        "<collision>\n"
        "                  (else <visual>) boxes, cylinders, spheres and STL "
        "or OBJ\n"
        "                  meshes\n"
        "  --inertia-from-geometry  estimate them for every moving link "
        "without an\n"
        "                  <inertial>, also in a file that has some\n"
        "  --package-path DIR  where package://PKG/... meshes are: "
        "DIR/PKG/..., or\n"
        "                  DIR/... when DIR is named PKG; repeatable, looked "
        "in\n"
        "                  before ROS_PACKAGE_PATH and the directories "
        "above the\n"
        "                  URDF\n"
        "  --no-check      skip compiling the model and checking M\n"
        "  -h, --help      this help\n\n"
        "Refused: a negative mass, a negative principal moment beyond the "
        "rounding\nof the file's digits, a kinematics-only file whose "
        "geometry is not found,\nfloating and planar joints (flexmill models "
        "fixed-base machines: freeze\nthem), xacro (expand it first: xacro "
        "ROBOT.urdf.xacro > ROBOT.urdf).\n\n"
        "exit codes: 0 success, 1 failure, 2 bad usage or input\n", NSTATES);
}

// every note of the importer on stderr
static void put_note(void *ctx, const char *msg)
{
    (void)ctx;
    fprintf(stderr, "%s\n", msg);
}

//---- the check of M ----

typedef struct check_ctx {
    int compile;           /* compile and check M, or only read back */
    const char *out;       /* the final output, for messages         */
    int nbody, ndof, nact, nparam;
    char name[FM_NAME_MAX];
} check_ctx;

// uniform in [lo, hi) from a 64-bit LCG (the same states every run)
static double rnd(unsigned long long *s, double lo, double hi)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

// state k: zero, then random within each DOF's limits (a revolute joint
// without them anywhere, a prismatic one within 0.5 m, a spring within a
// small deflection)
static void check_state(const fm_topo *t, const fm_model *m, int k,
                        unsigned long long *s, double *q)
{
    for (int b = 0; b < t->nbody; b++) {
        int i = fm_topo_dof_of_body(t, b);
        if (i < 0)
            continue;
        const fm_body *y = &t->body[b];
        double lo = y->joint == FM_JOINT_REVOLUTE ? -M_PI : -0.5;
        double hi = -lo;
        if (!y->actuated)
            lo = -0.01, hi = 0.01;
        else if (isfinite(m->q_lo[i]) && isfinite(m->q_hi[i]))
            lo = m->q_lo[i], hi = m->q_hi[i];
        q[i] = k == 0 ? 0 : rnd(s, lo, hi);
    }
}

// the DOFs along M's eigenvector of its smallest eigenvalue, and the
// bodies they move whose inertias were kept unchecked, into msg
static void explain(const fm_topo *t, const fm_model *m, const double *M,
                    char *msg, size_t size)
{
    int n = m->ndof, lwork = 64 * (n + 2), info = 0;
    double *a = malloc((size_t)n * n * sizeof *a), *w = malloc(n * sizeof *w);
    double *work = malloc(lwork * sizeof *work);
    size_t len = 0;
    msg[0] = 0;
    if (!a || !w || !work)
        goto done;
    memcpy(a, M, (size_t)n * n * sizeof *a);
    dsyev_("V", "U", &n, a, &n, w, work, &lwork, &info);
    if (info != 0)
        goto done;
    double big = 0;
    for (int i = 0; i < n; i++)
        big = fmax(big, fabs(a[i]));
    len += snprintf(msg + len, size - len, "smallest eigenvalue %.3g, along "
                    "the DOFs", w[0]);
    for (int i = 0; i < n && len < size; i++)
        if (fabs(a[i]) >= 0.3 * big)
            len += snprintf(msg + len, size - len, " %s", m->dof_name[i]);
    int first = 1;
    for (int b = 0; b < t->nbody && len < size; b++) {
        if (!t->body[b].inertia_unchecked)
            continue;
        // moved by an involved DOF: one of its ancestors is one
        int moved = 0;
        for (int c = b; c >= 0 && !moved; c = t->body[c].parent) {
            int i = fm_topo_dof_of_body(t, c);
            moved = i >= 0 && fabs(a[i]) >= 0.3 * big;
        }
        if (moved) {
            len += snprintf(msg + len, size - len, "%s%s", first ?
                            "; they move bodies whose inertias were kept as "
                            "the file has them: " : ", ", t->body[b].name);
            first = 0;
        }
    }
    if (!first && len < size)
        len += snprintf(msg + len, size - len, " (see the warnings; "
                        "--fix-inertia corrects them)");
    // a motor without rotor inertia ahead of a joint spring: the motor
    // coordinate moves nothing of its own
    for (int b = 0; b < t->nbody && len < size; b++) {
        const fm_body *y = &t->body[b];
        int i = fm_topo_dof_of_body(t, b);
        if (i < 0 || !y->actuated || y->armature != 0 ||
            fabs(a[i]) < 0.3 * big)
            continue;
        for (int c = b + 1; c < t->nbody; c++)
            if (t->body[c].parent == b && !t->body[c].actuated &&
                t->body[c].flex == FM_FLEX_JOINT) {
                len += snprintf(msg + len, size - len, "; %s is an actuated "
                                "joint followed by joint flexibility: it "
                                "needs an armature (the rotor inertia, "
                                "overlay 'armature')", y->name);
                break;
            }
    }
done:
    free(a);
    free(w);
    free(work);
}

// read the written model back; compile it and check M at NSTATES states
static int check_model(void *vctx, const char *yaml, fm_error *err)
{
    check_ctx *c = vctx;
    fm_topo t;
    if (fm_topo_read_yaml(yaml, &t, err))
        return -1;
    c->nbody = t.nbody;
    c->ndof = fm_topo_ndof(&t);
    c->nparam = t.nparam;
    c->nact = 0;
    for (int i = 0; i < t.nbody; i++)
        c->nact += fm_body_is_dof(&t.body[i]) && t.body[i].actuated;
    snprintf(c->name, sizeof c->name, "%s", t.name);
    if (!c->compile) {
        fm_topo_free(&t);
        return 0;
    }
    fm_load_opts lo = {0};
    lo.backend = FM_BACKEND_TCC;
    fm_model *m = fm_model_build(&t, &lo, NULL, err);
    fm_data *d = m ? fm_data_new(m, err) : NULL;
    int n = c->ndof, rc = m && d ? 0 : -1;
    double *q = calloc(n + 1, sizeof *q), *qd = calloc(n + 1, sizeof *qd);
    double *A = calloc((size_t)n * n + 1, sizeof *A);
    if (!rc && (!q || !qd || !A)) {
        fm_error_set(err, FM_FAIL, "out of memory");
        rc = -1;
    }
    unsigned long long seed = 0x5eed;
    for (int k = 0; k < NSTATES && !rc; k++) {
        check_state(&t, m, k, &seed, q);
        const double *M = fm_data_eval_at(m, d, 0, FM_MASS, q, qd);
        int info = 0, finite = 1;
        for (int i = 0; i < n * n; i++)
            finite &= isfinite(M[i]) != 0;
        memcpy(A, M, (size_t)n * n * sizeof *A);
        if (finite)
            dpotrf_("L", &n, A, &n, &info);
        // positive definite beyond rounding: a singular M can factor with
        // pivots of rounding size
        double dmax = 0, pmin = INFINITY;
        for (int i = 0; finite && info == 0 && i < n; i++) {
            dmax = fmax(dmax, M[i * n + i]);
            pmin = fmin(pmin, A[i * n + i] * A[i * n + i]);
        }
        if (finite && info == 0 && pmin >= 1e-12 * dmax)
            continue;
        char why[900] = "not finite";
        if (finite)
            explain(&t, m, M, why, sizeof why);
        char qs[400];
        size_t len = 0;
        for (int i = 0; i < n && len + 16 < sizeof qs; i++)
            len += snprintf(qs + len, sizeof qs - len, "%s%.4g", i ? "," : "",
                            q[i]);
        fm_error_set(err, FM_BADINPUT, "%s: the mass matrix M is not "
                     "positive definite at q = (%s%s): %s; nothing written",
                     c->out, qs, len + 16 >= sizeof qs ? ",..." : "", why);
        rc = -1;
    }
    free(q);
    free(qd);
    free(A);
    fm_data_free(d);
    fm_model_free(m);
    fm_topo_free(&t);
    return rc;
}

// "JOINT" or "JOINT=V"
static int parse_freeze(const char *cmd, char *s, fm_urdf_freeze *f)
{
    char *eq = strchr(s, '=');
    f->joint = s;
    f->value = 0;
    if (!eq)
        return 0;
    *eq = 0;
    double v;
    if (!s[0] || cli_parse_list(eq + 1, &v, 1) != 1)
        return cli_usage_error(cmd, "--freeze %s=%s: expected JOINT or "
                               "JOINT=VALUE (rad or m)", s, eq + 1);
    f->value = v;
    return 0;
}

int cmd_import_urdf(int argc, char **argv)
{
    const char *cmd = "import-urdf";
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return FM_OK;
    }
    const char *in = NULL, *out = NULL, *tcp = NULL, *overlay = NULL;
    static fm_urdf_freeze freeze[MAX_FREEZE];
    static const char *pkg[MAX_PACKAGE_PATH];
    int nfreeze = 0, npkg = 0, fix = 0, strict = 0, nocheck = 0, all = 0;
    double density = 0;
    for (int i = 1; i < argc; i++) {
        const char **opt = !strcmp(argv[i], "-o")          ? &out
                           : !strcmp(argv[i], "--tcp")     ? &tcp
                           : !strcmp(argv[i], "--overlay") ? &overlay
                                                           : NULL;
        if (opt) {
            if (i + 1 >= argc)
                return cli_usage_error(cmd, "%s needs a value", argv[i]);
            *opt = argv[++i];
        } else if (!strcmp(argv[i], "--freeze")) {
            if (i + 1 >= argc)
                return cli_usage_error(cmd, "--freeze needs a joint");
            if (nfreeze == MAX_FREEZE)
                return cli_usage_error(cmd, "at most %d --freeze",
                                       MAX_FREEZE);
            if (parse_freeze(cmd, argv[++i], &freeze[nfreeze++]))
                return FM_BADINPUT;
        } else if (!strcmp(argv[i], "--package-path")) {
            if (i + 1 >= argc)
                return cli_usage_error(cmd, "--package-path needs a "
                                       "directory");
            if (npkg == MAX_PACKAGE_PATH)
                return cli_usage_error(cmd, "at most %d --package-path",
                                       MAX_PACKAGE_PATH);
            pkg[npkg++] = argv[++i];
        } else if (!strcmp(argv[i], "--density")) {
            if (i + 1 >= argc || cli_parse_list(argv[i + 1], &density, 1)
                != 1 || !(density > 0))
                return cli_usage_error(cmd, "--density needs a positive "
                                       "number (kg/m^3)");
            i++;
        } else if (!strcmp(argv[i], "--inertia-from-geometry")) {
            all = 1;
        } else if (!strcmp(argv[i], "--fix-inertia")) {
            fix = 1;
        } else if (!strcmp(argv[i], "--strict")) {
            strict = 1;
        } else if (!strcmp(argv[i], "--no-check")) {
            nocheck = 1;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_usage_error(cmd, "unknown option '%s'", argv[i]);
        } else if (in) {
            return cli_usage_error(cmd, "one URDF file, not '%s' and '%s'",
                                   in, argv[i]);
        } else {
            in = argv[i];
        }
    }
    if (!in)
        return cli_usage_error(cmd, "no URDF file given");
    if (!out)
        return cli_usage_error(cmd, "no output given (-o MODEL.yaml)");
    if (fix && strict)
        return cli_usage_error(cmd, "--fix-inertia and --strict exclude "
                               "each other");
    if (strict && (all || density > 0))
        return cli_usage_error(cmd, "--strict estimates no inertia from "
                               "geometry: no %s with it", all ?
                               "--inertia-from-geometry" : "--density");

    // the model must read back, and (unless --no-check) compile with an
    // M positive definite, before it replaces the output
    check_ctx cc = {0};
    cc.compile = !nocheck;
    cc.out = out;
    fm_urdf_opts o = {0};
    o.overlay_path = overlay;
    o.tcp_link = tcp;
    o.inertia = fix ? FM_URDF_FIX : strict ? FM_URDF_STRICT : FM_URDF_KEEP;
    o.freeze = freeze;
    o.nfreeze = nfreeze;
    o.density = density;
    o.geometry_all = all;
    o.package_path = pkg;
    o.npackage_path = npkg;
    o.note = put_note;
    o.check = check_model;
    o.check_ctx = &cc;
    fm_error err = {0};
    if (fm_urdf_import_opts(in, out, &o, &err))
        return cli_report(&err);
    fprintf(stderr, "%s: model '%s', %d bodies, %d DOFs (%d actuated), %d "
                    "parameters%s\n", out, cc.name, cc.nbody, cc.ndof,
            cc.nact, cc.nparam, nocheck ? "" : "; M positive definite at "
            "the states checked");
    return FM_OK;
}
