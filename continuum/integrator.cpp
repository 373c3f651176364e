#include "continuum/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace bedwave::continuum {

void run_output_schedule(const IntegratorOptions& opt, IntegrationResult& res,
                         const std::function<bool(double t)>& store,
                         const std::function<Advance(double tout)>& advance) {
    bool go_on = store(0.0);
    const long n_out = std::max(1L, std::lround(std::ceil(opt.t_end / opt.output_interval - 1e-9)));
    for (long k = 1; k <= n_out && go_on; ++k) {
        const double tout = std::min(opt.t_end, static_cast<double>(k) * opt.output_interval);
        const Advance a = advance(tout);
        res.t_reached = a.t;
        if (!a.failure.empty()) {
            res.failure = a.failure;
            break;
        }
        go_on = store(a.t);
    }
    res.completed = res.failure.empty() && res.t_reached >= opt.t_end * (1.0 - 1e-12);
    if (res.failure.empty() && !res.completed) res.failure = "stopped by the snapshot callback";
}

}  // namespace bedwave::continuum
