/* build_info.h: the build a benchmark was compiled in.  FM_BUILD_TYPE,
 * FM_BUILD_CC and FM_BUILD_FLAGS are compile definitions from CMake
 * (FM_BUILD_INFO in the top CMakeLists.txt), so every figure printed
 * carries the optimisation it was measured with. */
#ifndef FM_BENCH_BUILD_INFO_H
#define FM_BENCH_BUILD_INFO_H

#include <stdio.h>

#ifndef FM_BUILD_TYPE
#define FM_BUILD_TYPE "unknown"
#define FM_BUILD_CC "unknown"
#define FM_BUILD_FLAGS ""
#endif

// "build: Release, GNU 12.2.0, flags -O3 -DNDEBUG"
static inline void fm_bench_print_build(FILE *f)
{
    fprintf(f, "build: %s, %s, flags %s\n", FM_BUILD_TYPE, FM_BUILD_CC,
            FM_BUILD_FLAGS[0] ? FM_BUILD_FLAGS : "(none)");
}

#endif
