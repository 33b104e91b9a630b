/* ident.c: the name rule that keeps input files from injecting anything
 * into generated C.  Every name that reaches generated code (model, body,
 * DOF and parameter names) passes fm_ident_ok first. */
#include <string.h>

#include "base/ident.h"

// the one list of words no name may take: C11 keywords, the arguments of
// every generated kernel, the math.h functions the generated code may
// call, the macros of <math.h> (which would expand inside a declaration)
// and of the generated code, and names of the C library it may see
static const char *const reserved[] = {
    "auto", "break", "case", "char", "const", "continue", "default", "do",
    "double", "else", "enum", "extern", "float", "for", "goto", "if",
    "inline", "int", "long", "register", "restrict", "return", "short",
    "signed", "sizeof", "static", "struct", "switch", "typedef", "union",
    "unsigned", "void", "volatile", "while", "asm", "typeof",
    "q", "qd", "p", "out", "w",
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh",
    "tanh", "exp", "exp2", "log", "log2", "log10", "pow", "sqrt", "cbrt",
    "hypot", "fabs", "floor", "ceil", "fmod", "round", "trunc", "fmin",
    "fmax", "fma", "copysign", "sincos",
    "NAN", "INFINITY", "HUGE", "HUGE_VAL", "HUGE_VALF", "HUGE_VALL",
    "MAXFLOAT", "DOMAIN", "SING", "OVERFLOW", "UNDERFLOW", "TLOSS", "PLOSS",
    "M_PI", "isnan", "isinf", "isfinite", "isnormal", "signbit",
    "fpclassify", "math_errhandling", "isgreater", "isless", "FM_CHUNK",
    "main", "NULL", "errno", "size_t", "math",
    NULL,
};

int fm_ident_reserved(const char *s)
{
    for (int i = 0; reserved[i]; i++)
        if (strcmp(s, reserved[i]) == 0)
            return 1;
    return 0;
}

int fm_ident_ok(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= FM_NAME_MAX)
        return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        int alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                    c == '_';
        if (!alpha && !(i > 0 && c >= '0' && c <= '9'))
            return 0;
    }
    // reserved to the implementation by the C standard, and to flexmill
    if (s[0] == '_' && (s[1] == '_' || (s[1] >= 'A' && s[1] <= 'Z')))
        return 0;
    if (strncmp(s, "fm_", 3) == 0 || strncmp(s, "FM_", 3) == 0)
        return 0;
    return !fm_ident_reserved(s);
}

