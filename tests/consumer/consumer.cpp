// consumer.cpp: consumer.c in C++: the same output, through flexmill.h's
// extern "C" declarations (a mangled name would not link)
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "flexmill.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: consumer_cxx MODEL.yaml Q1,Q2,...\n");
        return 2;
    }
    fm_error err = {};
    std::unique_ptr<fm_model, void (*)(fm_model *)> m(
        fm_model_load(argv[1], nullptr, &err), fm_model_free);
    if (!m) {
        std::fprintf(stderr, "consumer_cxx: %s\n", err.msg);
        return 1;
    }
    std::unique_ptr<fm_data, void (*)(fm_data *)> d(fm_data_new(m.get(), &err),
                                                    fm_data_free);
    if (!d) {
        std::fprintf(stderr, "consumer_cxx: %s\n", err.msg);
        return 1;
    }
    std::vector<double> q;
    std::stringstream ss(argv[2]);
    for (std::string item; std::getline(ss, item, ',');)
        q.push_back(std::stod(item));
    if ((int)q.size() != m->ndof) {
        std::fprintf(stderr, "consumer_cxx: need %d values of q\n", m->ndof);
        return 2;
    }
    std::copy(q.begin(), q.end(), d->q);
    const double *M = fm_data_eval(m.get(), d.get(), 0, FM_MASS);
    std::printf("model %s ndof %d\n", m->name, m->ndof);
    int k = fm_model_param(m.get(), "spindle_mass");
    std::printf("spindle_mass %.17g\n", k >= 0 ? m->param_default[k] : -1.0);
    for (int i = 0; i < m->ndof; i++)
        for (int j = 0; j < m->ndof; j++)
            std::printf("%.17g%c", M[i * m->ndof + j],
                        j + 1 < m->ndof ? ' ' : '\n');
    return 0;
}
