/* main.c: `flexmill SUBCOMMAND ...`, dispatch only */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"gen", cmd_gen, "generate the C dynamics of a robot model"},
    {"inspect", cmd_inspect, "show DOFs, op counts, sparsity and equations"},
    {"eval", cmd_eval, "evaluate M, h, F, TCP pose and Jacobians at a state"},
    {"bench", cmd_bench, "time the generated kernels (libtcc and system cc)"},
    {"import-urdf", cmd_import_urdf, "convert a URDF robot into a YAML model"},
    {"mill", cmd_mill, "mill a job with an ideally stiff machine"},
};
#define NCOMMANDS (int)(sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    fprintf(f, "usage: flexmill COMMAND [ARGS]   (flexmill COMMAND --help)\n\n"
               "flexmill predicts how a flexible industrial robot deviates "
               "while milling\nand corrects its toolpath offline.\n\n"
               "commands:\n");
    for (int i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-12s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nexit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return FM_BADINPUT;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") ||
        !strcmp(argv[1], "help")) {
        usage(stdout);
        return FM_OK;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("flexmill %s\n", FM_VERSION);
        return FM_OK;
    }
    for (int i = 0; i < NCOMMANDS; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "flexmill: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return FM_BADINPUT;
}
