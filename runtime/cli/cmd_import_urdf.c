/* cmd_import_urdf.c: `flexmill import-urdf ROBOT.urdf [--tcp LINK]
 * [--overlay FILE] -o MODEL.yaml` converts a URDF robot into a YAML model */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "generator/topo.h"

static void usage(FILE *f)
{
    fprintf(f,
        "usage: flexmill import-urdf ROBOT.urdf [--tcp LINK] [--overlay FILE]"
        " -o MODEL.yaml\n\n"
        "Convert a URDF robot into a flexmill YAML model (docs/model-format.md"
        ").\nrevolute, continuous, prismatic and fixed joints are supported;"
        " the root\nlink (the one that is no joint's child) becomes the base."
        "  Bodies keep the\nURDF link names ('-', '.' and other characters "
        "become '_').\n\n"
        "options:\n"
        "  -o FILE         the YAML model to write (required)\n"
        "  --tcp LINK      the link carrying the TCP (default: the last link "
        "in\n"
        "                  depth-first order, the tip of a chain)\n"
        "  --overlay FILE  YAML marking joints flexible, per URDF joint "
        "name:\n"
        "                    j2: {unactuated: {k: 1e5, d: 100}}\n"
        "                    j3: {triaxial: {kz: .., kx: .., ky: .., dz: .., "
        "dx: .., dy: ..},\n"
        "                         armature: 2}\n"
        "                    j4: {torsional: {k: .., d: ..}}\n"
        "  -h, --help      this help\n\n"
        "exit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

int cmd_import_urdf(int argc, char **argv)
{
    const char *cmd = "import-urdf";
    if (cli_wants_help(argc, argv)) {
        usage(stdout);
        return FM_OK;
    }
    const char *in = NULL, *out = NULL, *tcp = NULL, *overlay = NULL;
    for (int i = 1; i < argc; i++) {
        const char **opt = !strcmp(argv[i], "-o")          ? &out
                           : !strcmp(argv[i], "--tcp")     ? &tcp
                           : !strcmp(argv[i], "--overlay") ? &overlay
                                                           : NULL;
        if (opt) {
            if (i + 1 >= argc)
                return cli_usage_error(cmd, "%s needs a value", argv[i]);
            *opt = argv[++i];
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

    fm_error err = {0};
    if (fm_urdf_import(in, overlay, tcp, out, &err))
        return cli_report(&err);
    // read the result back: what was written must be a valid model
    fm_topo t;
    if (fm_topo_read_yaml(out, &t, &err))
        return cli_report(&err);
    int nact = 0;
    for (int i = 0; i < t.nbody; i++)
        nact += t.body[i].joint != FM_JOINT_FIXED && t.body[i].actuated;
    fprintf(stderr, "%s: model '%s', %d bodies, %d DOFs (%d actuated), %d "
                    "parameters\n", out, t.name, t.nbody, fm_topo_ndof(&t),
            nact, t.nparam);
    fm_topo_free(&t);
    return FM_OK;
}
