#include "compare/interpolation.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace bedwave::compare {

struct PhiInterpolator::Gsl {
    gsl_interp* interp = nullptr;
    gsl_interp_accel* accel = nullptr;
    ~Gsl() {
        if (interp) gsl_interp_free(interp);
        if (accel) gsl_interp_accel_free(accel);
    }
};

PhiInterpolator::PhiInterpolator(const std::vector<double>& x, const std::vector<double>& y,
                                 InterpKind kind) {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
        if (std::isfinite(x[i]) && std::isfinite(y[i])) order.push_back(i);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
    // De-duplicate: gsl_interp needs strictly increasing x; average y over equal x.
    for (std::size_t k = 0; k < order.size();) {
        std::size_t j = k;
        double sum = 0.0;
        while (j < order.size() && x[order[j]] == x[order[k]]) sum += y[order[j++]];
        x_.push_back(x[order[k]]);
        y_.push_back(sum / static_cast<double>(j - k));
        k = j;
    }
    if (x_.size() < 2) return;
    const gsl_interp_type* type =
        (kind == InterpKind::Steffen && x_.size() >= 3) ? gsl_interp_steffen : gsl_interp_linear;
    gsl_ = std::make_unique<Gsl>();
    gsl_->interp = gsl_interp_alloc(type, x_.size());
    gsl_->accel = gsl_interp_accel_alloc();
    gsl_interp_init(gsl_->interp, x_.data(), y_.data(), x_.size());
}

PhiInterpolator::~PhiInterpolator() = default;
PhiInterpolator::PhiInterpolator(PhiInterpolator&&) noexcept = default;
PhiInterpolator& PhiInterpolator::operator=(PhiInterpolator&&) noexcept = default;

double PhiInterpolator::x_min() const {
    return usable() ? x_.front() : std::numeric_limits<double>::quiet_NaN();
}
double PhiInterpolator::x_max() const {
    return usable() ? x_.back() : std::numeric_limits<double>::quiet_NaN();
}

bool PhiInterpolator::in_range(double x) const {
    return usable() && std::isfinite(x) && x >= x_.front() && x <= x_.back();
}

double PhiInterpolator::operator()(double x) const {
    if (!in_range(x)) return std::numeric_limits<double>::quiet_NaN();
    double y = 0.0;
    // x is inside the range, so gsl_interp_eval_e cannot fail with GSL_EDOM.
    if (gsl_interp_eval_e(gsl_->interp, x_.data(), y_.data(), x, gsl_->accel, &y) != GSL_SUCCESS) {
        return std::numeric_limits<double>::quiet_NaN();
    }
    return y;
}

}  // namespace bedwave::compare
