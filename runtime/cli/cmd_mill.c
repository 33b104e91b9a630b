/* cmd_mill.c: placeholder until its owner lands it (replace this file) */
#include <stdio.h>
#include "cli.h"

int cmd_mill(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "flexmill: 'mill' is not built yet\n");
    return FM_FAIL;
}
