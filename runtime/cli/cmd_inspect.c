/* cmd_inspect.c: placeholder until its owner lands it (replace this file) */
#include <stdio.h>
#include "cli.h"

int cmd_inspect(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "flexmill: 'inspect' is not built yet\n");
    return FM_FAIL;
}
