/* load_cc.c: compile generated code with the system compiler into a
 * cached shared object, then dlopen it.
 *
 * The cache key hashes everything that decides the object code (source,
 * flags, compiler identity, and the CPU that -march=native targets), so a
 * hit never needs checking.  Every file
 * appears by rename only, so concurrent processes building the same key
 * each produce a complete file and the last rename wins harmlessly.
 */
#include <dlfcn.h>
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "base/out.h"
#include "load/load.h"

// -march=native is legitimate: the object is built on the machine using it
// and a call without prototype must fail here as it does under tcc.
// cc_flags[MARCH] is replaced by -march=$FLEXMILL_CC_MARCH when that is set
// (valgrind, for one, cannot run AVX-512 code)
static const char *const cc_flags[] = {
    "-O2", "-march=native", "-fPIC", "-shared",
    "-Werror=implicit-function-declaration"};
#define NFLAGS (int)(sizeof cc_flags / sizeof cc_flags[0])
#define MARCH 1

// the flags in force: cc_flags, with the -march of the environment
static void current_flags(const char *flags[NFLAGS], char march[80])
{
    for (int i = 0; i < NFLAGS; i++)
        flags[i] = cc_flags[i];
    const char *m = getenv("FLEXMILL_CC_MARCH");
    if (!m || !*m || strlen(m) > 60)
        return;
    for (const char *c = m; *c; c++) // an argument, never a shell word, but
        if (!isalnum((unsigned char)*c) && !strchr("-_.", *c)) // keep it sane
            return;
    snprintf(march, 80, "-march=%s", m);
    flags[MARCH] = march;
}

//---- helpers ----

// 64-bit FNV-1a, continued from h over n bytes
static uint64_t fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

// run argv (no shell); its stdout and stderr go into out (truncated,
// NUL-terminated); returns the exit status, or -1 if it could not run
static int run_capture(char *const argv[], char *out, size_t size)
{
    int fd[2];
    if (pipe(fd) < 0)
        return -1;
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return -1;
    }
    if (pid == 0) {
        dup2(fd[1], 1);
        dup2(fd[1], 2);
        close(fd[0]);
        close(fd[1]);
        execvp(argv[0], argv);
        _exit(127);
    }
    close(fd[1]);
    size_t len = 0;
    char sink[4096];
    for (;;) {
        // keep draining after the buffer is full, or the child blocks
        char *dst = len + 1 < size ? out + len : sink;
        size_t room = len + 1 < size ? size - 1 - len : sizeof sink;
        ssize_t r = read(fd[0], dst, room);
        if (r < 0 && errno == EINTR)
            continue;
        if (r <= 0)
            break;
        if (dst != sink)
            len += (size_t)r;
    }
    out[len] = 0;
    close(fd[0]);
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    if (!WIFEXITED(status))
        return -1;
    return WEXITSTATUS(status);
}

// keep the first nlines lines of s, without a trailing newline
static void first_lines(char *s, int nlines)
{
    for (char *p = s; *p; p++)
        if (*p == '\n' && --nlines == 0) {
            *p = 0;
            break;
        }
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == ' '))
        s[--n] = 0;
}

// the cache directory: explicit, $XDG_CACHE_HOME/flexmill, ~/.cache/flexmill
static int cache_dir_of(const char *dir, char *buf, size_t size, fm_error *err)
{
    const char *xdg = getenv("XDG_CACHE_HOME");
    const char *home = getenv("HOME");
    int n;
    if (dir && *dir)
        n = snprintf(buf, size, "%s", dir);
    else if (xdg && *xdg)
        n = snprintf(buf, size, "%s/flexmill", xdg);
    else if (home && *home)
        n = snprintf(buf, size, "%s/.cache/flexmill", home);
    else {
        fm_error_set(err, FM_FAIL, "cc: no cache directory: set "
                                   "XDG_CACHE_HOME or HOME");
        return FM_FAIL;
    }
    if (n < 0 || (size_t)n >= size) {
        fm_error_set(err, FM_FAIL, "cc: cache directory path too long");
        return FM_FAIL;
    }
    return fm_mkdir_p(buf, err) ? FM_FAIL : FM_OK;
}

// the CPU's model name and feature flags, hashed: -march=native code from
// another machine sharing the cache (an NFS home) may not run here
static uint64_t cpu_hash(uint64_t h)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f)
        return h;
    char line[4096];
    int seen = 0;
    while (seen < 2 && fgets(line, sizeof line, f))
        if (!strncmp(line, "model name", 10) || !strncmp(line, "flags", 5)) {
            h = fnv1a(h, line, strlen(line));
            seen++;
        }
    fclose(f);
    return h;
}

// cache key of src as this compiler with these flags would build it here
static int cache_key(const char *src, uint64_t *key, fm_error *err)
{
    char version[512];
    char *argv[] = {(char *)FM_SYSTEM_CC, "--version", NULL};
    if (run_capture(argv, version, sizeof version) != 0) {
        fm_error_set(err, FM_FAIL, "cc: cannot run %s", FM_SYSTEM_CC);
        return FM_FAIL;
    }
    first_lines(version, 1);
    uint64_t h = 0xcbf29ce484222325ull;
    h = fnv1a(h, src, strlen(src) + 1);
    const char *flags[NFLAGS];
    char march[80];
    current_flags(flags, march);
    for (int i = 0; i < NFLAGS; i++)
        h = fnv1a(h, flags[i], strlen(flags[i]) + 1);
    h = fnv1a(h, FM_SYSTEM_CC, sizeof FM_SYSTEM_CC);
    h = fnv1a(h, version, strlen(version) + 1);
    *key = cpu_hash(h);
    return FM_OK;
}

//---- build ----

// write KEY.c and compile it into so_path through a temporary + rename
static int build_so(const char *src, const char *c_path, const char *so_path,
                    const fm_progress *progress, fm_error *err)
{
    fm_out o;
    FILE *f = fm_out_open(&o, c_path, err);
    if (!f)
        return FM_FAIL;
    fputs(src, f);
    if (fm_out_commit(&o, err))
        return FM_FAIL;

    char tmp[1200];
    snprintf(tmp, sizeof tmp, "%.1100s.tmpXXXXXX", so_path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        fm_error_set(err, FM_FAIL, "cc: cannot create %s: %s", tmp,
                     FM_STRERROR(errno));
        return FM_FAIL;
    }
    close(fd);

    const char *flags[NFLAGS];
    char march[80];
    current_flags(flags, march);
    char *argv[NFLAGS + 7];
    int n = 0;
    argv[n++] = (char *)FM_SYSTEM_CC;
    for (int i = 0; i < NFLAGS; i++)
        argv[n++] = (char *)flags[i];
    argv[n++] = "-o";
    argv[n++] = tmp;
    argv[n++] = (char *)c_path;
    argv[n++] = "-lm";
    argv[n] = NULL;

    char stage[1200];
    snprintf(stage, sizeof stage, "compiling %s with %s", c_path,
             FM_SYSTEM_CC);
    fm_progress_report(progress, stage, 0, 1);
    char msg[4096];
    int rc = run_capture(argv, msg, sizeof msg);
    if (rc != 0) {
        unlink(tmp);
        first_lines(msg, 6);
        fm_error_set(err, FM_FAIL, "cc: %s failed on %s (exit %d):\n%s",
                     FM_SYSTEM_CC, c_path, rc, msg);
        return FM_FAIL;
    }
    if (rename(tmp, so_path) < 0) {
        unlink(tmp);
        fm_error_set(err, FM_FAIL, "cc: cannot rename %s: %s", tmp,
                     FM_STRERROR(errno));
        return FM_FAIL;
    }
    fm_progress_report(progress, stage, 1, 1);
    return FM_OK;
}

// dlopen so_path and look up every kernel
static int open_so(const char *so_path, const char *prefix,
                   fm_kernel fn[FM_NQUANT], void **code, fm_error *err)
{
    void *h = dlopen(so_path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fm_error_set(err, FM_FAIL, "cc: dlopen %s: %s", so_path, dlerror());
        return FM_FAIL;
    }
    for (int k = 0; k < FM_NQUANT; k++) {
        char name[FM_NAME_MAX + 32];
        snprintf(name, sizeof name, "%s_%s", prefix, fm_quantity_name[k]);
        void *p = dlsym(h, name);
        if (!p) {
            fm_error_set(err, FM_FAIL, "cc: %s has no function %s", so_path,
                         name);
            dlclose(h);
            return FM_FAIL;
        }
        memcpy(&fn[k], &p, sizeof p);
    }
    *code = h;
    return FM_OK;
}

// cache hit: dlopen; miss: build through temporaries, then dlopen
int fm_compile_cc(const char *src, const char *prefix, const char *cache_dir,
                  const fm_progress *progress, fm_kernel fn[FM_NQUANT],
                  void **code, int *built, char *path, size_t path_size,
                  fm_error *err)
{
    char dir[1024], name[64], c_path[1100], so_path[1100];
    uint64_t key;
    *code = NULL;
    if (built)
        *built = 0;
    if (cache_dir_of(cache_dir, dir, sizeof dir, err) ||
        cache_key(src, &key, err))
        return FM_FAIL;
    snprintf(name, sizeof name, "%016llx.c", (unsigned long long)key);
    fm_path_join(c_path, sizeof c_path, dir, name);
    snprintf(name, sizeof name, "%016llx.so", (unsigned long long)key);
    fm_path_join(so_path, sizeof so_path, dir, name);
    if (path)
        snprintf(path, path_size, "%s", so_path);

    if (access(so_path, R_OK) == 0) {
        fm_error scratch = {0};
        if (open_so(so_path, prefix, fn, code, &scratch) == FM_OK)
            return FM_OK;
        // a damaged or foreign file under our key: rebuild it
        char note[2300];
        snprintf(note, sizeof note, "cached %s unusable (%.1000s), rebuilding",
                 so_path, scratch.msg);
        fm_progress_report(progress, note, 0, 0);
    }
    if (build_so(src, c_path, so_path, progress, err))
        return FM_FAIL;
    if (built)
        *built = 1;
    return open_so(so_path, prefix, fn, code, err);
}

// a function of the dlopen'ed object by name, or NULL
fm_kernel fm_cc_kernel(void *code, const char *name)
{
    void *p = dlsym(code, name);
    fm_kernel fn = NULL;
    if (p)
        memcpy(&fn, &p, sizeof p);
    return fn;
}

fm_kernel fm_compiled_kernel(enum fm_backend b, void *code, const char *name)
{
    return b == FM_BACKEND_TCC ? fm_tcc_kernel(code, name)
                               : fm_cc_kernel(code, name);
}

void fm_compiled_free(enum fm_backend b, void *code)
{
    if (!code)
        return;
    if (b == FM_BACKEND_TCC)
        fm_tcc_free(code);
    else
        dlclose(code);
}
