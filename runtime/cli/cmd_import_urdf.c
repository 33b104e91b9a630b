/* cmd_import_urdf.c: placeholder until its owner lands it (replace this file) */
#include <stdio.h>
#include "cli.h"

int cmd_import_urdf(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "flexmill: 'import_urdf' is not built yet\n");
    return FM_FAIL;
}
