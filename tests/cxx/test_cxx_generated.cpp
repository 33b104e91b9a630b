// test_cxx_generated.cpp: a C++ program that links generated/tx200.c
// statically, as a user who ships the generated code does: the kernels and
// the model's data (tx200_param_default, _param_name, _dof_name,
// _dof_actuated) come from the generated files alone.  They must agree
// with what the runtime reads from models/tx200.yaml, and M evaluated with
// the exported defaults must be the runtime's M at the same state.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "flexmill.h"
#include "tx200.h"

static int failures = 0;

#define CHECK(cond, ...)                                                     \
    do {                                                                     \
        if (!(cond)) {                                                       \
            std::fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__,     \
                         #cond);                                             \
            std::fprintf(stderr, __VA_ARGS__);                               \
            std::fprintf(stderr, "\n");                                      \
            failures++;                                                      \
        }                                                                    \
    } while (0)

int main()
{
    const char *src = std::getenv("FM_SOURCE_DIR");
    std::string model = std::string(src ? src : ".") + "/models/tx200.yaml";

    // the static code alone: sizes, data, M with the exported defaults
    static_assert(tx200_NDOF == 40 && tx200_NACT == 6, "TX200: 40 DOFs, 6 actuated");
    std::vector<double> q(tx200_NDOF), qd(tx200_NDOF), w(tx200_NWORK),
        M(tx200_NOUT_mass);
    for (int i = 0; i < tx200_NDOF; i++) // actuated: a pose; springs: deflected
        q[i] = tx200_dof_actuated[i] ? 0.25 * (i % 5) - 0.4 : 2e-3 * (i % 3 - 1);
    tx200_mass(q.data(), qd.data(), tx200_param_default, M.data(), w.data());
    int nact = 0;
    for (int i = 0; i < tx200_NDOF; i++)
        nact += tx200_dof_actuated[i];
    CHECK(nact == tx200_NACT, "%d actuated flags set", nact);
    CHECK(std::strcmp(tx200_dof_name[0], "link1") == 0, "first DOF '%s'",
          tx200_dof_name[0]);
    CHECK(tx200_param_default[tx200_P_spindle_mass] == 30, "spindle_mass %g",
          tx200_param_default[tx200_P_spindle_mass]);
    CHECK(std::strcmp(tx200_param_name[tx200_P_spindle_mass], "spindle_mass") == 0,
          "'%s'", tx200_param_name[tx200_P_spindle_mass]);
    for (int i = 0; i < tx200_NDOF; i++)
        CHECK(M[i * tx200_NDOF + i] > 0, "M[%d][%d] = %g", i, i, M[i * tx200_NDOF + i]);

    // the runtime's model of the same file
    fm_error err = {};
    fm_model *m = fm_model_load(model.c_str(), nullptr, &err);
    if (!m) {
        std::fprintf(stderr, "FAIL: %s\n", err.msg);
        return 1;
    }
    CHECK(m->ndof == tx200_NDOF && m->nparam == tx200_NPARAM &&
              m->nact == tx200_NACT,
          "runtime: %d DOFs, %d parameters, %d actuated", m->ndof, m->nparam,
          m->nact);
    for (int i = 0; i < m->nparam && i < tx200_NPARAM; i++) {
        CHECK(std::strcmp(m->param_name[i], tx200_param_name[i]) == 0,
              "parameter %d: '%s' against '%s'", i, m->param_name[i],
              tx200_param_name[i]);
        // bit for bit: the generated literal reads back exactly
        CHECK(m->param_default[i] == tx200_param_default[i],
              "%s: %.17g against %.17g", m->param_name[i], m->param_default[i],
              tx200_param_default[i]);
    }
    for (int i = 0; i < m->ndof && i < tx200_NDOF; i++) {
        CHECK(std::strcmp(m->dof_name[i], tx200_dof_name[i]) == 0,
              "DOF %d: '%s' against '%s'", i, m->dof_name[i], tx200_dof_name[i]);
        CHECK(m->dof_actuated[i] == tx200_dof_actuated[i], "DOF %d (%s)", i,
              tx200_dof_name[i]);
    }
    fm_data *d = fm_data_new(m, &err);
    CHECK(d != nullptr, "%s", err.msg);
    if (d) {
        std::copy(q.begin(), q.end(), d->q);
        const double *Mr = fm_data_eval(m, d, 0, FM_MASS);
        double worst = 0;
        for (int i = 0; i < tx200_NDOF; i++)
            for (int j = 0; j < tx200_NDOF; j++) {
                double scale = std::sqrt(M[i * tx200_NDOF + i] * M[j * tx200_NDOF + j]);
                worst = std::fmax(worst, std::fabs(M[i * tx200_NDOF + j] -
                                                   Mr[i * tx200_NDOF + j]) / scale);
            }
        // gcc (this file's build) against libtcc (the runtime's default)
        CHECK(worst < 1e-12, "M differs from the runtime's by %.3g (relative)", worst);
        std::printf("static tx200 M against the runtime's: worst relative "
                    "difference %.2g; M[0][0] = %.10g kg m^2\n", worst, M[0]);
    }
    fm_data_free(d);
    fm_model_free(m);
    if (failures)
        std::fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
