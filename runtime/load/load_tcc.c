/* load_tcc.c: compile generated code in memory with libtcc.
 *
 * libtcc 0.9.27 keeps compiler state in globals (tcc_state, the symbol and
 * token tables): Debian's build serialises inside, the upstream release
 * may not.  One mutex therefore covers every libtcc call (new, compile,
 * relocate, symbol lookup, delete), so models may be loaded and freed from
 * any number of threads; the compiled kernels run without it.  tcc reads
 * the floating constants of the source with strtod, so it compiles in the
 * C locale (the calling thread's only).
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libtcc.h>

#include "base/num.h"
#include "load/load.h"

static pthread_mutex_t tcc_lock = PTHREAD_MUTEX_INITIALIZER;

//---- diagnostics ----

// tcc reports through a callback; keep the first message, which names the
// cause, and count the rest
typedef struct tcc_diag {
    char first[512];
    int count;
} tcc_diag;

// error callback: remember the first message
static void diag_collect(void *opaque, const char *msg)
{
    tcc_diag *d = opaque;
    if (d->count++ == 0)
        snprintf(d->first, sizeof d->first, "%s", msg);
}

// copy line `line` (1-based) of src into buf, truncated
static void source_line(const char *src, int line, char *buf, size_t size)
{
    const char *s = src;
    for (int i = 1; i < line && s; i++) {
        s = strchr(s, '\n');
        if (s)
            s++;
    }
    buf[0] = 0;
    if (!s)
        return;
    size_t n = strcspn(s, "\n");
    if (n >= size)
        n = size - 1;
    memcpy(buf, s, n);
    buf[n] = 0;
}

// "tcc: <string>:12: error: x" plus the offending generated line
static void diag_report(const tcc_diag *d, const char *src, const char *prefix,
                        fm_error *err)
{
    char line[200] = "";
    const char *at = strstr(d->first, "<string>:");
    if (at)
        source_line(src, atoi(at + 9), line, sizeof line);
    fm_error_set(err, FM_FAIL, "tcc: generated code of %s: %s%s%s%s", prefix,
                 d->first[0] ? d->first : "compilation failed",
                 line[0] ? "\n  | " : "", line,
                 d->count > 1 ? "\n  (and more errors)" : "");
}

//---- compile ----

// the C math the emitter may use, bound explicitly: without a binding tcc
// resolves them only by accident
static int add_math(TCCState *s)
{
    static const struct {
        const char *name;
        double (*fn1)(double);
        double (*fn2)(double, double);
    } math[] = {
        {"sin", sin, NULL},   {"cos", cos, NULL},   {"sqrt", sqrt, NULL},
        {"tan", tan, NULL},   {"fabs", fabs, NULL}, {"exp", exp, NULL},
        {"log", log, NULL},   {"asin", asin, NULL}, {"acos", acos, NULL},
        {"atan", atan, NULL}, {"atan2", NULL, atan2}, {"pow", NULL, pow},
        {"hypot", NULL, hypot},
    };
    for (size_t i = 0; i < sizeof math / sizeof math[0]; i++) {
        const void *p = math[i].fn1 ? (const void *)math[i].fn1
                                    : (const void *)math[i].fn2;
        if (tcc_add_symbol(s, math[i].name, p) < 0)
            return FM_FAIL;
    }
    return 0;
}

// one TCCState per compiled file; its memory holds the code.  Called with
// tcc_lock held
static int compile_locked(const char *src, const char *prefix,
                          fm_kernel fn[FM_NQUANT], void **code, fm_error *err)
{
    tcc_diag diag = {0};
    *code = NULL;
    TCCState *s = tcc_new();
    if (!s) {
        fm_error_set(err, FM_FAIL, "tcc: cannot create a compiler state");
        return FM_FAIL;
    }
    tcc_set_error_func(s, &diag, diag_collect);
    tcc_set_lib_path(s, FM_TCC_LIB_DIR);
    // a call without prototype silently returns int: warnings are errors
    tcc_set_options(s, "-Werror");
    tcc_add_sysinclude_path(s, FM_TCC_LIB_DIR "/include");
    tcc_add_sysinclude_path(s, "/usr/include");
    tcc_add_sysinclude_path(s, "/usr/include/x86_64-linux-gnu");
    tcc_set_output_type(s, TCC_OUTPUT_MEMORY);

    if (tcc_compile_string(s, src) < 0 || diag.count > 0 || add_math(s) < 0 ||
        tcc_relocate(s, TCC_RELOCATE_AUTO) < 0 || diag.count > 0) {
        diag_report(&diag, src, prefix, err);
        tcc_delete(s);
        return FM_FAIL;
    }
    for (int k = 0; k < FM_NQUANT; k++) {
        char name[FM_NAME_MAX + 32];
        snprintf(name, sizeof name, "%s_%s", prefix, fm_quantity_name[k]);
        void *p = tcc_get_symbol(s, name);
        if (!p) {
            fm_error_set(err, FM_FAIL, "tcc: generated code has no function %s",
                         name);
            tcc_delete(s);
            return FM_FAIL;
        }
        // object to function pointer: what dlsym also relies on (POSIX)
        memcpy(&fn[k], &p, sizeof p);
    }
    *code = s;
    return FM_OK;
}

// compile under the lock, numbers read in the C locale
int fm_compile_tcc(const char *src, const char *prefix, fm_kernel fn[FM_NQUANT],
                   void **code, fm_error *err)
{
    pthread_mutex_lock(&tcc_lock);
    locale_t loc = fm_locale_c();
    int rc = compile_locked(src, prefix, fn, code, err);
    fm_locale_restore(loc);
    pthread_mutex_unlock(&tcc_lock);
    return rc;
}

// a function of compiled code by name, or NULL
fm_kernel fm_tcc_kernel(void *code, const char *name)
{
    pthread_mutex_lock(&tcc_lock);
    void *p = tcc_get_symbol(code, name);
    pthread_mutex_unlock(&tcc_lock);
    fm_kernel fn = NULL;
    if (p)
        memcpy(&fn, &p, sizeof p);
    return fn;
}

void fm_tcc_free(void *code)
{
    pthread_mutex_lock(&tcc_lock);
    tcc_delete(code);
    pthread_mutex_unlock(&tcc_lock);
}
