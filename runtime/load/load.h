/* load.h: from generated C source to callable kernels.
 *
 * Two backends compile one generated file (fm_code) and look up its
 * PREFIX_<quantity> functions:
 *  - libtcc compiles in memory in tens of milliseconds; the code dies with
 *    the TCCState (fm_compiled_free);
 *  - the system compiler builds a shared object once per distinct source,
 *    cached under a key that hashes source, flags and compiler version, so
 *    later loads only dlopen it.
 * fm_model_load (flexmill.h) chains reader, generator and one backend; the
 * pieces are here for the commands and tests that time or vary them.
 * Models may be loaded and freed from several threads at once: libtcc
 * keeps global compiler state, so its calls are serialised by a mutex
 * (load_tcc.c); the system compiler runs as a child process.  The loaded
 * kernels are reentrant and may be called from any number of threads,
 * each with its own fm_data.
 */
#ifndef FM_LOAD_H
#define FM_LOAD_H

#include "flexmill.h"

struct fm_topo;
struct fm_code;

/* what one load did, for `flexmill bench` and the cache tests */
typedef struct fm_load_stats {
    double gen_s[2];     /* generation (flex, rigid), seconds          */
    double compile_s[2]; /* compile + symbol lookup, seconds           */
    int cc_built[2];     /* FM_BACKEND_CC: 1 compiled, 0 cache hit     */
    char cc_path[2][1024]; /* FM_BACKEND_CC: the shared object used    */
} fm_load_stats;

/* compile src with libtcc and look up the kernels named prefix_<quantity>
 * into fn; *code receives the state to free with fm_compiled_free */
int fm_compile_tcc(const char *src, const char *prefix, fm_kernel fn[FM_NQUANT],
                   void **code, fm_error *err);

/* build (or find in the cache) a shared object of src with the system
 * compiler, dlopen it and look up the kernels; *built tells which (may be
 * NULL); path (may be NULL) receives the shared object's path; progress
 * (may be NULL) hears of builds */
int fm_compile_cc(const char *src, const char *prefix, const char *cache_dir,
                  const fm_progress *progress, fm_kernel fn[FM_NQUANT],
                  void **code, int *built, char *path, size_t path_size,
                  fm_error *err);

/* the function `name` in code that fm_compile_tcc or fm_compile_cc
 * returned (for kernels beyond fm_quantity, PREFIX_mass_h); NULL if absent */
fm_kernel fm_compiled_kernel(enum fm_backend b, void *code, const char *name);
fm_kernel fm_tcc_kernel(void *code, const char *name);
fm_kernel fm_cc_kernel(void *code, const char *name);

/* release one backend's code (non-NULL) */
void fm_tcc_free(void *code);

/* release what fm_compile_tcc or fm_compile_cc returned (NULL is fine) */
void fm_compiled_free(enum fm_backend b, void *code);

/* the compilable text of generated code: c_src, with an #include of its
 * own header replaced by h_src (tcc cannot include from memory); malloc'd */
char *fm_code_source(const struct fm_code *c, fm_error *err);

/* generate and compile both variants of a topology already in memory;
 * stats may be NULL */
fm_model *fm_model_build(const struct fm_topo *t, const fm_load_opts *opts,
                         fm_load_stats *stats, fm_error *err);

#endif
