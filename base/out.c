/* out.c: atomic output files and the JSON writer */
#include "base/num.h"
#include "base/out.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

//---- atomic files ----

FILE *fm_out_open(fm_out *o, const char *path, fm_error *err)
{
    memset(o, 0, sizeof *o);
    if (strlen(path) >= sizeof o->path) {
        fm_error_set(err, FM_BADINPUT, "%s: output path too long", path);
        return NULL;
    }
    strcpy(o->path, path);
    // same directory as the destination, so that rename() is atomic
    snprintf(o->tmp, sizeof o->tmp, "%s.tmpXXXXXX", path);
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        fm_error_set(err, FM_FAIL, "%s: cannot create: %s", path,
                     FM_STRERROR(errno));
        o->tmp[0] = 0;
        return NULL;
    }
    o->f = fdopen(fd, "w");
    if (!o->f) {
        fm_error_set(err, FM_FAIL, "%s: cannot open: %s", path,
                     FM_STRERROR(errno));
        close(fd);
        unlink(o->tmp);
        o->tmp[0] = 0;
        return NULL;
    }
    // mkstemp creates 0600; results are ordinary files
    fchmod(fd, 0644);
    return o->f;
}

int fm_out_commit(fm_out *o, fm_error *err)
{
    if (!o->f)
        return FM_FAIL;
    int bad = ferror(o->f);
    if (fflush(o->f) != 0)
        bad = 1;
    if (fclose(o->f) != 0)
        bad = 1;
    o->f = NULL;
    if (bad) {
        fm_error_set(err, FM_FAIL, "%s: write failed: %s", o->path,
                     FM_STRERROR(errno));
        unlink(o->tmp);
        o->tmp[0] = 0;
        return FM_FAIL;
    }
    if (rename(o->tmp, o->path) != 0) {
        fm_error_set(err, FM_FAIL, "%s: cannot rename into place: %s",
                     o->path, FM_STRERROR(errno));
        unlink(o->tmp);
        o->tmp[0] = 0;
        return FM_FAIL;
    }
    o->tmp[0] = 0;
    return FM_OK;
}

void fm_out_abort(fm_out *o)
{
    if (o->f) {
        fclose(o->f);
        o->f = NULL;
    }
    if (o->tmp[0]) {
        unlink(o->tmp);
        o->tmp[0] = 0;
    }
}

int fm_mkdir_p(const char *dir, fm_error *err)
{
    char buf[1024];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf) {
        fm_error_set(err, FM_BADINPUT, "bad output directory '%s'", dir);
        return FM_BADINPUT;
    }
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != 0)
            continue;
        char c = buf[i];
        buf[i] = 0;
        if (mkdir(buf, 0755) != 0 && errno != EEXIST) {
            fm_error_set(err, FM_FAIL, "%s: cannot create directory: %s",
                         buf, FM_STRERROR(errno));
            return FM_FAIL;
        }
        buf[i] = c;
    }
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        fm_error_set(err, FM_FAIL, "%s: not a directory", dir);
        return FM_FAIL;
    }
    return FM_OK;
}

int fm_path_join(char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    return (n < 0 || (size_t)n >= size) ? FM_BADINPUT : FM_OK;
}

//---- JSON ----

void fm_json_init(fm_json *j, FILE *f)
{
    memset(j, 0, sizeof *j);
    j->f = f;
}

// separator, indentation and key of the next member
static void member(fm_json *j, const char *key)
{
    if (j->depth > 0) {
        fputs(j->count[j->depth] ? ",\n" : "\n", j->f);
        j->count[j->depth]++;
        for (int i = 0; i < j->depth; i++)
            fputs("  ", j->f);
    }
    if (key) {
        fputc('"', j->f);
        fputs(key, j->f); // keys are ours, never input
        fputs("\": ", j->f);
    }
}

static void open_(fm_json *j, const char *key, char c)
{
    member(j, key);
    fputc(c, j->f);
    if (j->depth < 63)
        j->depth++;
    j->count[j->depth] = 0;
}

static void close_(fm_json *j, char c)
{
    int had = j->count[j->depth];
    if (j->depth > 0)
        j->depth--;
    if (had) {
        fputc('\n', j->f);
        for (int i = 0; i < j->depth; i++)
            fputs("  ", j->f);
    }
    fputc(c, j->f);
}

void fm_json_obj(fm_json *j, const char *key) { open_(j, key, '{'); }
void fm_json_arr(fm_json *j, const char *key) { open_(j, key, '['); }
void fm_json_end_obj(fm_json *j) { close_(j, '}'); }
void fm_json_end_arr(fm_json *j) { close_(j, ']'); }

// %.17g with '.' whatever the program's locale
static void num(FILE *f, double v)
{
    if (isfinite(v)) {
        locale_t loc = fm_locale_c();
        fprintf(f, "%.17g", v);
        fm_locale_restore(loc);
    } else {
        fputs("null", f);
    }
}

void fm_json_num(fm_json *j, const char *key, double v)
{
    member(j, key);
    num(j->f, v);
}

void fm_json_int(fm_json *j, const char *key, long v)
{
    member(j, key);
    fprintf(j->f, "%ld", v);
}

void fm_json_bool(fm_json *j, const char *key, int v)
{
    member(j, key);
    fputs(v ? "true" : "false", j->f);
}

void fm_json_str(fm_json *j, const char *key, const char *s)
{
    member(j, key);
    fputc('"', j->f);
    for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
        if (*c == '"' || *c == '\\')
            fprintf(j->f, "\\%c", *c);
        else if (*c < 0x20)
            fprintf(j->f, "\\u%04x", *c);
        else
            fputc(*c, j->f);
    }
    fputc('"', j->f);
}

// a short numeric vector stays on one line
void fm_json_nums(fm_json *j, const char *key, const double *v, int n)
{
    member(j, key);
    fputc('[', j->f);
    for (int i = 0; i < n; i++) {
        if (i)
            fputs(", ", j->f);
        num(j->f, v[i]);
    }
    fputc(']', j->f);
}

void fm_json_mat(fm_json *j, const char *key, const double *v, int rows,
                 int cols)
{
    fm_json_arr(j, key);
    for (int r = 0; r < rows; r++)
        fm_json_nums(j, NULL, v + (size_t)r * cols, cols);
    fm_json_end_arr(j);
}

void fm_json_done(fm_json *j) { fputc('\n', j->f); }
