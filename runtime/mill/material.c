/* material.c: cutting coefficients of a work material (YAML reader) and
 * the tool checks that go with them */
#include <math.h>
#include <string.h>

#include "mill/mill.h"
#include "base/yamlin.h"

//---- tool ----

// plausible sizes only: catches unit mistakes (m for mm)
int fm_tool_check(const fm_tool *t, fm_error *err)
{
    if (!(t->diameter > 0 && t->diameter < 1))
        fm_error_set(err, FM_BADINPUT, "tool diameter %g m out of (0, 1)",
                     t->diameter);
    else if (t->teeth < 1 || t->teeth > 64)
        fm_error_set(err, FM_BADINPUT, "tool teeth %d out of [1, 64]",
                     t->teeth);
    else if (!(t->helix >= 0 && t->helix < 80 * M_PI / 180))
        fm_error_set(err, FM_BADINPUT, "helix angle %g deg out of [0, 80)",
                     t->helix * 180 / M_PI);
    else if (!(t->flute_len > 0 && t->flute_len < 1))
        fm_error_set(err, FM_BADINPUT, "flute length %g m out of (0, 1)",
                     t->flute_len);
    else
        return FM_OK;
    return FM_BADINPUT;
}

//---- material ----

// edge coefficients per dz whichever length the file used
void fm_material_edge_dz(const fm_material *m, double helix, double ke_dz[3])
{
    // ds = dz / cos(beta): a per-edge-length coefficient weighs more per dz
    double f = m->edge_per_ds ? 1 / cos(helix) : 1;
    for (int i = 0; i < 3; i++)
        ke_dz[i] = m->ke[i] * f;
}

static const char *const material_keys[] = {
    "name", "source", "note", "stand_in", "Ktc", "Krc", "Kac", "Kte",
    "Kre", "Kae", "edge_per", NULL};

// read one coefficient: N/mm^2 or N/mm in the file, times scale for SI
static int read_coef(fm_ydoc *d, yaml_node_t *root, const char *key,
                     double scale, double *out, fm_error *err)
{
    yaml_node_t *n = fm_ymap_need(d, root, key, err);
    double v;
    if (!n || fm_ynum_range(d, n, -1e5, 1e5, &v, err))
        return FM_BADINPUT;
    *out = v * scale;
    return FM_OK;
}

// read and check a material file
int fm_material_load(fm_material *m, const char *path, fm_error *err)
{
    static const char *const per[] = {"dz", "ds", NULL};
    static const char *const kc[] = {"Ktc", "Krc", "Kac"};
    static const char *const ke[] = {"Kte", "Kre", "Kae"};
    fm_ydoc d;
    memset(m, 0, sizeof *m);
    if (fm_ydoc_load(&d, path, err))
        return fm_error_code(err);
    yaml_node_t *root = fm_ydoc_root(&d), *n;
    int rc = FM_BADINPUT, which;
    if (fm_ymap_check(&d, root, material_keys, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "name", err)) ||
        fm_ystr(&d, n, m->name, sizeof m->name, err))
        goto done;
    if (!(n = fm_ymap_need(&d, root, "source", err)) ||
        fm_ystr(&d, n, m->source, sizeof m->source, err))
        goto done;
    if ((n = fm_ymap_get(&d, root, "stand_in")) &&
        fm_ybool(&d, n, &m->stand_in, err))
        goto done;
    for (int i = 0; i < 3; i++)
        if (read_coef(&d, root, kc[i], 1e6, &m->kc[i], err) ||
            read_coef(&d, root, ke[i], 1e3, &m->ke[i], err))
            goto done;
    // the tangential and radial cutting coefficients push against the cut
    if (m->kc[0] <= 0) {
        fm_yerr(&d, fm_ymap_get(&d, root, "Ktc"), err,
                "Ktc must be positive");
        goto done;
    }
    // explicit: the two conventions differ by 1/cos(beta), 15.5% at 30 deg
    if (!(n = fm_ymap_need(&d, root, "edge_per", err)) ||
        fm_yenum(&d, n, per, &which, err))
        goto done;
    m->edge_per_ds = which == 1;
    rc = FM_OK;
done:
    fm_ydoc_free(&d);
    return rc ? fm_error_code(err) : FM_OK;
}
