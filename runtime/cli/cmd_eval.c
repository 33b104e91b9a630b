/* cmd_eval.c: placeholder until its owner lands it (replace this file) */
#include <stdio.h>
#include "cli.h"

int cmd_eval(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "flexmill: 'eval' is not built yet\n");
    return FM_FAIL;
}
