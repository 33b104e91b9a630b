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
    {"simulate", cmd_simulate, "simulate a robot milling a job (flexible "
                               "robot, controller, cutting)"},
    {"compensate", cmd_compensate, "correct a robot job's toolpath by "
                                   "repeated simulations"},
};
#define NCOMMANDS (int)(sizeof commands / sizeof commands[0])

static void usage(FILE *f)
{
    fprintf(f, "usage: flexmill COMMAND [ARGS]   (flexmill COMMAND --help, "
               "flexmill help COMMAND)\n"
               "       flexmill --version\n\n"
               "flexmill predicts how a flexible industrial robot deviates "
               "while milling\nand corrects its toolpath offline.\n\n"
               "commands:\n");
    for (int i = 0; i < NCOMMANDS; i++)
        fprintf(f, "  %-12s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nexit codes: 0 success, 1 failure, 2 bad usage or input\n");
}

// the version, the build, and the commands
static void version(void)
{
    printf("flexmill %s\n", FM_VERSION);
#ifdef FM_BUILD_TYPE
    printf("build: %s, %s, flags %s\n", FM_BUILD_TYPE, FM_BUILD_CC,
           FM_BUILD_FLAGS[0] ? FM_BUILD_FLAGS : "(none)");
#endif
    printf("commands:");
    for (int i = 0; i < NCOMMANDS; i++)
        printf(" %s", commands[i].name);
    printf("\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return FM_BADINPUT;
    }
    // `flexmill help COMMAND` is `flexmill COMMAND --help`
    if (!strcmp(argv[1], "help") && argc >= 3) {
        for (int i = 0; i < NCOMMANDS; i++)
            if (!strcmp(argv[2], commands[i].name)) {
                char *args[] = {argv[2], "--help", NULL};
                return commands[i].run(2, args);
            }
        fprintf(stderr, "flexmill help: unknown command '%s'\n\n", argv[2]);
        usage(stderr);
        return FM_BADINPUT;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") ||
        (!strcmp(argv[1], "help") && argc == 2)) {
        usage(stdout);
        return FM_OK;
    }
    if (!strcmp(argv[1], "--version") || !strcmp(argv[1], "-V")) {
        version();
        return FM_OK;
    }
    for (int i = 0; i < NCOMMANDS; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "flexmill: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return FM_BADINPUT;
}
