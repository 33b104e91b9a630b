/* gentable.h: the kernels of the committed generated/NAME.c, compiled by the
 * system compiler and linked into test_generated.  CMake writes the table
 * (generated_table.c in the build tree) from the file names: one row per
 * generated file, i.e. per model variant (NAME and NAME_rigid). */
#ifndef FM_GENTABLE_H
#define FM_GENTABLE_H

#include "flexmill.h"

typedef struct fm_gen_kernel {
    const char *name; /* "mass", "h", ... as fm_quantity_name, "mass_h" */
    fm_kernel fn;
    int nout;         /* PREFIX_NOUT_name */
} fm_gen_kernel;

#define FM_GEN_NKERNEL (FM_NQUANT + 1)

typedef struct fm_gen_file {
    const char *prefix; /* NAME or NAME_rigid */
    int ndof, nbody, nwork, nparam;
    fm_gen_kernel k[FM_GEN_NKERNEL];
} fm_gen_file;

extern const fm_gen_file fm_gen_files[];
extern const int fm_gen_nfiles;

#endif
