/* cmd_gen.c: placeholder until its owner lands it (replace this file) */
#include <stdio.h>
#include "cli.h"

int cmd_gen(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "flexmill: 'gen' is not built yet\n");
    return FM_FAIL;
}
