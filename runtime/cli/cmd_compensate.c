/* cmd_compensate.c: `flexmill compensate JOB.yaml -o OUTDIR`, the
 * compensated toolpath of a robot milling job (comp/) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/out.h"
#include "cli/cli.h"
#include "cli/cli_model.h"
#include "cli/comp_out.h"
#include "comp/comp.h"

static void help(void)
{
    printf("usage: flexmill compensate JOB.yaml -o OUTDIR [options]\n\n"
           "Correct the job's toolpath offline by repeated coupled "
           "simulations (the\nflexible robot, its controller and the cut; "
           "see `flexmill simulate`):\nmirroring, node repositioning, node "
           "insertion, then the optimisation of\neq. 8 over the positions "
           "and velocities of the machining nodes.  Writes,\neach "
           "atomically:\n"
           "  OUTDIR/nodes.yaml       the compensated nodes (a node file: "
           "docs/trajectory.md)\n"
           "  OUTDIR/path.nc          the compensated path as G-code (G1 "
           "moves, stock frame)\n"
           "  OUTDIR/trajectories.csv per step: the ideal path, and the "
           "path sent and the\n"
           "                          simulated TCP for the initial, "
           "repositioned and final\n"
           "                          (optimised) nodes\n"
           "  OUTDIR/summary.json     machining error per stage, nodes "
           "added, simulations,\n"
           "                          time per stage, settings\n"
           "  OUTDIR/*.svg, *.png     deviation against y per stage, entry "
           "and exit close-ups,\n"
           "                          cost history\n"
           "  OUTDIR/report.html      all of it, self-contained\n\n"
           "The job's compensation: section (docs/compensation.md) sets the "
           "defaults of\nthe settings below; the options override it.\n\n"
           "options:\n"
           "  -o, --out DIR          output directory (created if missing)\n"
           "  --model FILE           robot model instead of the job's\n"
           "  --param NAME=V         override a model parameter "
           "(repeatable)\n"
           "  --evaluate-on FILE     replay the result on another model "
           "(e.g. with every\n"
           "                         stiffness 20%% lower) and report the "
           "gain that remains\n"
           "  --eval-param NAME=V    parameter of the --evaluate-on model "
           "(repeatable)\n"
           "  --stages LIST          comma list of mirror,reposition,insert,"
           "optimise\n"
           "                         (default: all)\n"
           "  --method M             gauss-newton (default) or lbfgs (the "
           "paper's)\n"
           "  --cost C               tcp (eq. 8, default) or workpiece (eq. "
           "11's dexel\n"
           "                         deviations, squared, plus --vel-weight "
           "x the TCP\n"
           "                         velocity error; with --method lbfgs)\n"
           "  --vel-weight S2        the workpiece cost's velocity weight, "
           "s^2 (0)\n"
           "  --threshold UM         insertion target, max error in matter, "
           "um (10)\n"
           "  --max-insert N         nodes insertion may add (32)\n"
           "  --min-spacing MM       insertion keeps nodes this far apart "
           "(tool D/4)\n"
           "  --max-mirror N         mirroring rounds after each insertion "
           "round (4)\n"
           "  --max-reposition N     repositioning rounds (8)\n"
           "  --max-iter N           optimisation iterations (4)\n"
           "  --opt-nodes N          optimise the N nodes with the largest "
           "error\n"
           "                         around them (8; 0: every machining "
           "node)\n"
           "  --opt-vel 0|1          optimise the node velocities too (1)\n"
           "  --opt-time 0|1         and their time codes (0)\n"
           "  --edge-weight W        gamma of eq. 8 around the entry and "
           "exit (1)\n"
           "  --rejoin R             a perturbed run of the optimisation "
           "stops once\n"
           "                         it stays within R of its largest "
           "change (1e-5;\n"
           "                         0: full runs)\n"
           "  --bound-pos MM         eq. 9 bounds on node positions, +- mm "
           "(0.5)\n"
           "  --bound-vel MMS        eq. 9 bounds on node velocities, +- "
           "mm/s (5)\n"
           "  --threads N            parallel simulations (default: the "
           "cores)\n"
           "  --chord-tol UM         path.nc: G1 moves within this of the "
           "compensated\n"
           "                         trajectory, um (1)\n"
           "  --backend B            cc (default) or tcc\n"
           "  --no-plots             skip gnuplot\n"
           "  --progress             on stderr, per round: stage, cost, "
           "simulations,\n"
           "                         time, and the stage's time left\n\n"
           "exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

// a number option, strictly parsed
static int num_opt(const char *name, const char *s, double lo, double hi,
                   double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !(v >= lo && v <= hi))
        return cli_usage_error("compensate", "%s: '%s' is not a number in "
                               "[%g, %g]", name, s, lo, hi);
    *out = v;
    return FM_OK;
}

// --stages mirror,reposition,...
static int stages_opt(const char *s, fm_comp_cfg *c)
{
    static const char *const names[] = {"mirror", "reposition", "insert",
                                        "optimise"};
    int *on[4] = {&c->mirror, &c->reposition, &c->insert, &c->optimize};
    for (int i = 0; i < 4; i++)
        *on[i] = 0;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        int k = -1;
        for (int i = 0; i < 4; i++)
            if (!strcmp(tok, names[i]) ||
                (i == 3 && !strcmp(tok, "optimize")))
                k = i;
        if (k < 0)
            return cli_usage_error("compensate", "--stages: unknown stage "
                                   "'%s' (mirror, reposition, insert, "
                                   "optimise)", tok);
        *on[k] = 1;
    }
    return FM_OK;
}

// apply NAME=V overrides to param
static int params_opt(const fm_model *m, double *param, const char **pv,
                      int n, fm_error *err)
{
    for (int i = 0; i < n; i++)
        if (cli_param_set(m, param, pv[i], err))
            return FM_BADINPUT;
    return FM_OK;
}

// the parameter vector a run of sj on m uses (defaults, then the job's)
static double *job_params(const fm_simjob *sj, const fm_model *m,
                          fm_error *err)
{
    fm_simrun r;
    if (fm_simrun_init(&r, sj, m, NULL, err) != FM_OK)
        return NULL;
    double *p = malloc((m->nparam + 1) * sizeof *p);
    if (p)
        memcpy(p, r.param, m->nparam * sizeof *p);
    else
        fm_error_set(err, FM_FAIL, "out of memory");
    fm_simrun_free(&r);
    return p;
}

typedef struct opts {
    const char *job_path, *outdir, *model_path, *backend, *eval_model;
    const char *pv[64], *epv[64];
    int np, nep, progress, noplots;
    double chord_tol;
} opts;

// the command line into *o and *cfg (FM_OK, or an exit code)
static int parse(int argc, char **argv, opts *o, fm_comp_cfg *cfg)
{
    for (int i = 1; i < argc; i++) {
        const char *v;
        double x;
        if (cli_opt(argc, argv, &i, "-o", &v) ||
            cli_opt(argc, argv, &i, "--out", &v))
            o->outdir = v;
        else if (cli_opt(argc, argv, &i, "--model", &v))
            o->model_path = v;
        else if (cli_opt(argc, argv, &i, "--backend", &v))
            o->backend = v;
        else if (cli_opt(argc, argv, &i, "--evaluate-on", &v))
            o->eval_model = v;
        else if (cli_opt(argc, argv, &i, "--param", &v)) {
            if (o->np == 64)
                return cli_usage_error("compensate", "too many --param");
            o->pv[o->np++] = v;
        } else if (cli_opt(argc, argv, &i, "--eval-param", &v)) {
            if (o->nep == 64)
                return cli_usage_error("compensate", "too many --eval-param");
            o->epv[o->nep++] = v;
        } else if (cli_opt(argc, argv, &i, "--stages", &v)) {
            if (stages_opt(v, cfg))
                return FM_BADINPUT;
        } else if (cli_opt(argc, argv, &i, "--method", &v)) {
            if (!strcmp(v, "lbfgs"))
                cfg->method = FM_COMP_LBFGS;
            else if (!strcmp(v, "gauss-newton"))
                cfg->method = FM_COMP_GAUSS_NEWTON;
            else
                return cli_usage_error("compensate", "--method: lbfgs or "
                                       "gauss-newton, not '%s'", v);
        } else if (cli_opt(argc, argv, &i, "--cost", &v)) {
            if (!strcmp(v, "tcp"))
                cfg->cost = FM_COST_TCP;
            else if (!strcmp(v, "workpiece"))
                cfg->cost = FM_COST_WORKPIECE;
            else
                return cli_usage_error("compensate", "--cost: tcp or "
                                       "workpiece, not '%s'", v);
        } else if (cli_opt(argc, argv, &i, "--vel-weight", &v)) {
            if (num_opt("--vel-weight", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->vel_weight = x;
        } else if (cli_opt(argc, argv, &i, "--threshold", &v)) {
            if (num_opt("--threshold", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->threshold = x * 1e-6;
        } else if (cli_opt(argc, argv, &i, "--max-insert", &v)) {
            if (num_opt("--max-insert", v, 0, 100, &x))
                return FM_BADINPUT;
            cfg->max_insert = (int)x;
        } else if (cli_opt(argc, argv, &i, "--max-reposition", &v)) {
            if (num_opt("--max-reposition", v, 0, 100, &x))
                return FM_BADINPUT;
            cfg->max_reposition = (int)x;
        } else if (cli_opt(argc, argv, &i, "--min-spacing", &v)) {
            if (num_opt("--min-spacing", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->min_spacing = x * 1e-3;
        } else if (cli_opt(argc, argv, &i, "--max-mirror", &v)) {
            if (num_opt("--max-mirror", v, 0, 100, &x))
                return FM_BADINPUT;
            cfg->max_mirror = (int)x;
        } else if (cli_opt(argc, argv, &i, "--opt-nodes", &v)) {
            if (num_opt("--opt-nodes", v, 0, 10000, &x))
                return FM_BADINPUT;
            cfg->opt_nodes = (int)x;
        } else if (cli_opt(argc, argv, &i, "--opt-time", &v)) {
            if (num_opt("--opt-time", v, 0, 1, &x))
                return FM_BADINPUT;
            cfg->opt_time = (int)x;
        } else if (cli_opt(argc, argv, &i, "--opt-vel", &v)) {
            if (num_opt("--opt-vel", v, 0, 1, &x))
                return FM_BADINPUT;
            cfg->opt_vel = (int)x;
        } else if (cli_opt(argc, argv, &i, "--edge-weight", &v)) {
            if (num_opt("--edge-weight", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->edge_weight = x;
        } else if (cli_opt(argc, argv, &i, "--rejoin", &v)) {
            if (num_opt("--rejoin", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->rejoin = x;
        } else if (cli_opt(argc, argv, &i, "--max-iter", &v)) {
            if (num_opt("--max-iter", v, 0, 1000, &x))
                return FM_BADINPUT;
            cfg->max_iter = (int)x;
        } else if (cli_opt(argc, argv, &i, "--bound-pos", &v)) {
            if (num_opt("--bound-pos", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->bound_pos = x * 1e-3;
        } else if (cli_opt(argc, argv, &i, "--bound-vel", &v)) {
            if (num_opt("--bound-vel", v, -1e9, 1e9, &x))
                return FM_BADINPUT;
            cfg->bound_vel = x * 1e-3;
        } else if (cli_opt(argc, argv, &i, "--threads", &v)) {
            if (num_opt("--threads", v, 1, 64, &x))
                return FM_BADINPUT;
            cfg->threads = (int)x;
        } else if (cli_opt(argc, argv, &i, "--chord-tol", &v)) {
            if (num_opt("--chord-tol", v, 1e-3, 1e4, &x))
                return FM_BADINPUT;
            o->chord_tol = x * 1e-6;
        } else if (!strcmp(argv[i], "--progress"))
            o->progress = 1;
        else if (!strcmp(argv[i], "--no-plots"))
            o->noplots = 1;
        else if (argv[i][0] == '-')
            return cli_usage_error("compensate", "unknown option '%s'",
                                   argv[i]);
        else if (o->job_path)
            return cli_usage_error("compensate", "more than one job file");
        else
            o->job_path = argv[i];
    }
    return FM_OK;
}

int cmd_compensate(int argc, char **argv)
{
    fm_comp_cfg cfg;
    fm_comp_cfg_defaults(&cfg);
    if (cli_wants_help(argc, argv)) {
        help();
        return FM_OK;
    }
    // two passes: the first finds the job, whose compensation section sets
    // the defaults that the options of the second then override
    opts op = {.chord_tol = 1e-6};
    int prc = parse(argc, argv, &op, &cfg);
    if (prc != FM_OK)
        return prc;
    if (op.job_path) {
        fm_error jerr = {0};
        if (fm_comp_cfg_from_job(&cfg, op.job_path, &jerr))
            return cli_report(&jerr);
        op = (opts){.chord_tol = 1e-6};
        if ((prc = parse(argc, argv, &op, &cfg)) != FM_OK)
            return prc;
    }
    const char *job_path = op.job_path, *outdir = op.outdir;
    const char *model_path = op.model_path, *backend = op.backend;
    const char *eval_model = op.eval_model;
    const char **pv = op.pv, **epv = op.epv;
    int np = op.np, nep = op.nep, progress = op.progress;
    int noplots = op.noplots;
    double chord_tol = op.chord_tol;
    if (!job_path || !outdir)
        return cli_usage_error("compensate", "need JOB.yaml and -o OUTDIR");
    fm_error err = {0};
    if (fm_comp_cfg_check(&cfg, &err))
        return cli_report(&err);

    static fm_simjob sj; // large: off the stack
    if (fm_simjob_load(&sj, job_path, &err))
        return cli_report(&err);
    if (model_path)
        snprintf(sj.model_file, sizeof sj.model_file, "%s", model_path);
    fm_load_opts lo = {sj.backend, NULL, 0};
    if (backend && cli_backend("compensate", backend, &lo.backend)) {
        fm_simjob_free(&sj);
        return FM_BADINPUT;
    }
    fm_model *m = NULL, *me = NULL;
    double *param = NULL, *eparam = NULL;
    fm_traj out = {0};
    fm_comp_result res = {0};
    fm_comp_eval eval_before, eval_after;
    int rc = -1, have_eval = 0;
    if (!(m = fm_model_load(sj.model_file, &lo, &err)) ||
        !(param = job_params(&sj, m, &err)) ||
        params_opt(m, param, pv, np, &err) || fm_mkdir_p(outdir, &err) ||
        fm_comp_outputs_check(outdir, !noplots, &err))
        goto done;
    // the --evaluate-on model before the compensation: a bad file or
    // parameter fails at once, not after minutes of simulations
    if (eval_model && (!(me = fm_model_load(eval_model, &lo, &err)) ||
                       !(eparam = job_params(&sj, me, &err)) ||
                       params_opt(me, eparam, epv, nep, &err)))
        goto done;
    cli_progress prog = {0};
    fm_progress pr = {cli_progress_print, &prog};
    if (fm_comp_run(&sj, m, param, &cfg, &out, &res, progress ? &pr : NULL,
                    &err))
        goto done;
    if (eval_model) { // the same nodes on a model that is not the robot
        if (fm_comp_evaluate(&sj, me, eparam, &res.initial, &eval_before,
                             &err) ||
            fm_comp_evaluate(&sj, me, eparam, &out, &eval_after, &err))
            goto done;
        have_eval = 1;
    }
    fm_comp_outputs o = {&sj, m, param, &cfg, &res, &out, eval_model,
                         have_eval ? &eval_before : NULL,
                         have_eval ? &eval_after : NULL, !noplots,
                         chord_tol, me, eparam};
    if (fm_comp_write_outputs(&o, outdir, &err))
        goto done;
    const fm_comp_stage *s0 = &res.stage[0], *s1 = &res.stage[res.nstage - 1];
    fprintf(stderr, "compensate: max |error| in matter %.2f -> %.2f um, RMS "
            "%.2f -> %.2f um; %d nodes added, %ld simulations, %.1f s; "
            "report: %s/report.html\n", s0->eval.dev_3d.max * 1e6,
            s1->eval.dev_3d.max * 1e6, s0->eval.dev_3d.rms * 1e6,
            s1->eval.dev_3d.rms * 1e6, res.nodes_added, res.sims, res.secs,
            outdir);
    rc = 0;
done:
    fm_traj_free(&out);
    fm_comp_result_free(&res);
    free(param);
    free(eparam);
    fm_model_free(m);
    fm_model_free(me);
    fm_simjob_free(&sj);
    return rc ? cli_report(&err) : FM_OK;
}
