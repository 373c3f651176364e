// Interpolation of a branch's data at equal phi (GSL gsl_interp), used to compare the
// compaction branch with the dilation branch at the same volume fraction (paper eqs. [compute],
// [compute2]). The abscissae are sorted and de-duplicated (y averaged over equal x, which a
// plateau produces); outside [x_min, x_max] the result is NaN: no extrapolation.
#pragma once

#include <memory>
#include <vector>

namespace bedwave::compare {

enum class InterpKind {
    Linear,   // gsl_interp_linear: >= 2 distinct points
    Steffen,  // gsl_interp_steffen: monotone cubic, no overshoot; >= 3 points (else linear)
};

class PhiInterpolator {
  public:
    // Non-finite (x, y) pairs are dropped. With fewer than 2 distinct x every value is NaN.
    PhiInterpolator(const std::vector<double>& x, const std::vector<double>& y,
                    InterpKind kind = InterpKind::Linear);
    ~PhiInterpolator();
    PhiInterpolator(PhiInterpolator&&) noexcept;
    PhiInterpolator& operator=(PhiInterpolator&&) noexcept;
    PhiInterpolator(const PhiInterpolator&) = delete;
    PhiInterpolator& operator=(const PhiInterpolator&) = delete;

    double operator()(double x) const;  // NaN outside the range
    bool in_range(double x) const;
    bool usable() const { return x_.size() >= 2; }
    double x_min() const;
    double x_max() const;

  private:
    struct Gsl;
    std::vector<double> x_, y_;
    std::unique_ptr<Gsl> gsl_;
};

}  // namespace bedwave::compare
