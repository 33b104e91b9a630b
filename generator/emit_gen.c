/* emit_gen.c: the whole generator, topology to code, in one call.
 * Apart from emit.c so that tests of the emitter need no formulation. */
#include <string.h>

#include "generator/emit.h"

// topology -> formulation -> code, for the flexible or the rigid model
int fm_generate(const fm_topo *t, int rigid, const fm_emit_opts *opts,
                fm_code *out, fm_error *err)
{
    fm_topo r;
    fm_dyn d;
    char prefix[FM_NAME_MAX + 8];
    memset(out, 0, sizeof *out);
    memset(&r, 0, sizeof r);
    memset(&d, 0, sizeof d);
    snprintf(prefix, sizeof prefix, "%s%s", t->name, rigid ? "_rigid" : "");
    // the rigid model: every unactuated joint fixed at zero deflection
    if (rigid && fm_topo_rigid(t, &r, err))
        return FM_FAIL;
    const fm_topo *src = rigid ? &r : t;
    int rc = fm_dyn_build(src, &d, err);
    if (rc == FM_OK)
        rc = fm_emit(src, &d, prefix, opts, out, err);
    fm_dyn_free(&d);
    if (rigid)
        fm_topo_free(&r);
    return rc ? FM_FAIL : FM_OK;
}
