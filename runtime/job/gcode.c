/* gcode.c: the G-code subset of docs/job-format.md, into tool-path moves.
 *
 * Accepted: G0 G1 (motion), G17 (XY plane, the only one), G20/G21 (inch,
 * mm), G90/G91 (absolute, incremental), X Y Z, F (per minute), S (rpm),
 * M3 M4 M5, comments in parentheses or after ';', and '%' lines.  Any
 * other word is an error at its line and column: a program that means
 * something we would ignore must not run silently.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/num.h"
#include "job/job.h"

typedef struct gstate {
    const char *file;
    const fm_gcode_ctx *ctx;
    double pos[3];   /* m */
    double unit;     /* m per program unit */
    int incremental;
    int motion;      /* -1 none yet, 0 G0, 1 G1 */
    double feed;     /* m/s */
    int stopped;     /* after M5 */
    int line;
} gstate;

// one address word on a line
typedef struct gword {
    char letter;
    double value;
    int col;
} gword;

#define MAX_WORDS 32

// report at (line, col) of the current file; returns -1
static int gerr(const gstate *g, int col, fm_error *err, const char *fmt,
                const char *what)
{
    char msg[256];
    snprintf(msg, sizeof msg, fmt, what);
    fm_error_at(err, g->file, g->line, col, "%s", msg);
    return FM_BADINPUT;
}

// a strict decimal number at s: [+-] digits [. digits] or [+-] . digits
static int parse_value(const char *s, size_t *len, double *v)
{
    size_t i = 0, digits = 0;
    if (s[i] == '+' || s[i] == '-')
        i++;
    while (isdigit((unsigned char)s[i]))
        i++, digits++;
    if (s[i] == '.') {
        i++;
        while (isdigit((unsigned char)s[i]))
            i++, digits++;
    }
    if (!digits || i > 60)
        return FM_BADINPUT;
    char buf[64];
    memcpy(buf, s, i);
    buf[i] = 0;
    errno = 0;
    *v = fm_strtod(buf, NULL);
    if (errno == ERANGE || !isfinite(*v))
        return FM_BADINPUT;
    *len = i;
    return 0;
}

// split a line into words, dropping comments; -1 on a malformed word
static int split_words(const gstate *g, const char *s, gword *w, int *nw,
                       fm_error *err)
{
    int n = 0;
    for (size_t i = 0; s[i];) {
        int c = (unsigned char)s[i];
        if (c == ' ' || c == '\t' || c == '\r') {
            i++;
        } else if (c == ';') {
            break;
        } else if (c == '(') {
            const char *close = strchr(s + i, ')');
            if (!close)
                return gerr(g, (int)i + 1, err, "%s",
                            "unclosed comment '('");
            i = (size_t)(close - s) + 1;
        } else if (c == '%' && n == 0) {
            i++;
        } else if (isalpha(c)) {
            size_t len;
            if (n == MAX_WORDS)
                return gerr(g, (int)i + 1, err, "%s", "too many words on "
                            "one line");
            if (parse_value(s + i + 1, &len, &w[n].value)) {
                char what[2] = {(char)toupper(c), 0};
                return gerr(g, (int)i + 1, err, "word '%s' needs a decimal "
                            "number", what);
            }
            w[n].letter = (char)toupper(c);
            w[n].col = (int)i + 1;
            n++;
            i += 1 + len;
        } else {
            char what[2] = {(char)c, 0};
            if (!isprint(c))
                what[0] = '?';
            return gerr(g, (int)i + 1, err, "unexpected character '%s'",
                        what);
        }
    }
    *nw = n;
    return 0;
}

// an integer code (G1, M3): the value must be a whole number
static int code_of(const gword *w, int *code)
{
    double r = floor(w->value + 0.5);
    if (fabs(w->value - r) > 1e-9 || r < 0 || r > 1000)
        return FM_BADINPUT;
    *code = (int)r;
    return 0;
}

// apply one line's words in the order a controller does: modes, feed and
// spindle, then the motion
static int run_line(gstate *g, const gword *w, int nw, fm_path *p,
                    fm_error *err)
{
    double axis[3];
    int have[3] = {0, 0, 0}, axis_col = 0, code, cut_col = 0;
    for (int i = 0; i < nw; i++) {
        char L = w[i].letter;
        char what[32];
        snprintf(what, sizeof what, "%c%g", L, w[i].value);
        if (L == 'G') {
            if (code_of(&w[i], &code))
                return gerr(g, w[i].col, err, "unsupported G-code '%s'",
                            what);
            switch (code) {
            case 0: case 1: g->motion = code; cut_col = w[i].col; break;
            case 17: break;
            case 20: g->unit = 25.4e-3; break;
            case 21: g->unit = 1e-3; break;
            case 90: g->incremental = 0; break;
            case 91: g->incremental = 1; break;
            default:
                return gerr(g, w[i].col, err, "unsupported G-code '%s' "
                            "(supported: G0 G1 G17 G20 G21 G90 G91)", what);
            }
        } else if (L == 'M') {
            if (code_of(&w[i], &code) || (code != 3 && code != 4 &&
                                          code != 5))
                return gerr(g, w[i].col, err, "unsupported M-code '%s' "
                            "(supported: M3 M4 M5)", what);
            if (code == 5) {
                g->stopped = 1;
            } else if ((code == 3 ? -1 : 1) != g->ctx->dir) {
                return gerr(g, w[i].col, err, "'%s' contradicts the job's "
                            "spindle direction (one direction per job)",
                            what);
            } else {
                g->stopped = 0;
            }
        } else if (L == 'S') {
            if (fabs(w[i].value - g->ctx->rpm) > 1e-9 * g->ctx->rpm)
                return gerr(g, w[i].col, err, "'%s' differs from the job's "
                            "spindle speed (one speed per job)", what);
        } else if (L == 'X' || L == 'Y' || L == 'Z') {
            int k = L - 'X';
            if (have[k])
                return gerr(g, w[i].col, err, "axis word '%s' repeated on "
                            "one line", what);
            have[k] = 1;
            axis[k] = w[i].value;
            if (!axis_col)
                axis_col = w[i].col;
        } else if (L != 'F') {
            return gerr(g, w[i].col, err, "unsupported word '%s' (supported:"
                        " G M S F X Y Z)", what);
        }
    }
    // F after the units on its line: G20 F10 means 10 in/min
    for (int i = 0; i < nw; i++) {
        if (w[i].letter != 'F')
            continue;
        if (!(w[i].value > 0 && w[i].value < 1e6))
            return gerr(g, w[i].col, err, "%s", "feed F must be positive");
        g->feed = w[i].value * g->unit / 60;
    }
    if (!have[0] && !have[1] && !have[2])
        return 0;
    if (g->motion < 0)
        return gerr(g, axis_col, err, "%s", "coordinates without a motion "
                    "mode (G0 or G1)");
    if (g->motion == 1 && g->stopped)
        return gerr(g, cut_col ? cut_col : axis_col, err, "%s",
                    "G1 with the spindle stopped (M5)");
    fm_move m = {.rapid = g->motion == 0, .line = g->line,
                 .col = cut_col ? cut_col : axis_col};
    for (int k = 0; k < 3; k++) {
        double v = have[k] ? axis[k] * g->unit : 0;
        m.to[k] = g->incremental ? g->pos[k] + v
                                 : have[k] ? v : g->pos[k];
        if (fabs(m.to[k]) > 1e3)
            return gerr(g, axis_col, err, "%s", "coordinate beyond 1 km");
    }
    m.speed = m.rapid ? g->ctx->rapid : g->feed;
    if (fm_path_add(p, &m, err))
        return fm_error_code(err);
    memcpy(g->pos, m.to, sizeof g->pos);
    return 0;
}

// read the program line by line into moves
int fm_gcode_load(fm_path *p, const char *file, const fm_gcode_ctx *ctx,
                  fm_error *err)
{
    FILE *f = fopen(file, "r");
    if (!f) {
        fm_error_set(err, FM_BADINPUT, "%s: cannot open: %s", file,
                     FM_STRERROR(errno));
        return FM_BADINPUT;
    }
    gstate g = {.file = file, .ctx = ctx, .unit = 1e-3, .motion = -1,
                .feed = ctx->feed_default};
    memcpy(g.pos, p->n ? p->move[p->n - 1].to : p->start, sizeof g.pos);
    char buf[1024];
    int rc = 0;
    while (fgets(buf, sizeof buf, f)) {
        g.line++;
        size_t len = strlen(buf);
        if (len == sizeof buf - 1 && buf[len - 1] != '\n' && !feof(f)) {
            rc = gerr(&g, 1, err, "%s", "line longer than 1022 characters");
            break;
        }
        if (len && buf[len - 1] == '\n')
            buf[--len] = 0;
        if (memchr(buf, 0, len) != NULL && strlen(buf) != len) {
            rc = gerr(&g, (int)strlen(buf) + 1, err, "%s", "NUL character");
            break;
        }
        gword w[MAX_WORDS];
        int nw;
        if (split_words(&g, buf, w, &nw, err) || run_line(&g, w, nw, p, err)) {
            rc = fm_error_code(err);
            break;
        }
    }
    fclose(f);
    return rc;
}
