// The two-fluid scenes of cases/tfm and cases/stiff-extreme keep the regime they were written
// for (docs/numerics.md): the isothermal scenes' tfm.temperature gives a Hopf point, and it
// agrees with the closed form k_c^2 = (phi0 F_phi / sqrt(P') + F_v) / lambda_v (SPEC 4); the
// cold ktgm case is refused with a named key. Milliseconds: only the linear analysis runs.
#include <gtest/gtest.h>

#include <string>

#include "continuum/model.hpp"
#include "continuum/stability.hpp"
#include "continuum/tfm_run.hpp"
#include "core/errors.hpp"
#include "core/scene.hpp"

using namespace bedwave;
using namespace bedwave::continuum;

namespace {

std::string path_of(const std::string& rel) {
    return std::string(BEDWAVE_SOURCE_DIR) + "/" + rel;
}

}  // namespace

TEST(ContinuumCases, IsothermalScenesHaveAHopfPointEqualToTheClosedForm) {
    // lambda_c measured when the scenes were written (bedwave run ... stages = ["stability"]).
    const struct {
        const char* file;
        double lambda_c;
    } cases[] = {{"cases/tfm/isothermal-044.toml", 3.7739},
                 {"cases/tfm/isothermal-054.toml", 3.7496},
                 {"cases/tfm/isothermal-056.toml", 3.4909},
                 {"cases/tfm/isothermal-058.toml", 4.6811}};
    for (const auto& c : cases) {
        const Scene s = parse_scene_file(path_of(c.file));
        const TfmParams p = TfmParams::from_scene(s);
        const StabilityResult r = analyse_stability(p, s.stability);
        ASSERT_TRUE(r.k_critical.has_value()) << c.file << ": " << r.message;
        // 1e-3 relative: a changed closure or T would move lambda_c by far more.
        EXPECT_NEAR(*r.lambda_critical, c.lambda_c, 1e-3 * c.lambda_c) << c.file;
        const auto kc = isothermal_critical_wavenumber_closed_form(p);
        ASSERT_TRUE(kc.has_value()) << c.file;
        // Brent-refined root of the AD eigen-solver vs the closed form: round-off level.
        EXPECT_NEAR(*r.k_critical, *kc, 1e-7 * *kc) << c.file;
    }
}

TEST(ContinuumCases, KtgmSceneAt036HasItsHopfPointBelowTheBoxLength) {
    const Scene s = parse_scene_file(path_of("cases/tfm/ktgm-036.toml"));
    const StabilityResult r = analyse_stability(TfmParams::from_scene(s), s.stability);
    ASSERT_TRUE(r.lambda_critical.has_value()) << r.message;
    EXPECT_LT(*r.lambda_critical, s.box.size[2]);  // the L = 18 box is (weakly) unstable
    EXPECT_NEAR(*r.lambda_critical, 16.92, 0.01);
}

TEST(ContinuumCases, ColdKtgmIsRefusedNamingTheKey) {
    // The stability analysis accepts it (and says "ill-posed"); the time integration refuses
    // it before integrating.
    const Scene s = parse_scene_file(path_of("cases/stiff-extreme/tfm-ktgm-cold.toml"));
    EXPECT_TRUE(analyse_stability(TfmParams::from_scene(s), s.stability).ill_posed);
    try {
        TfmRunOptions o;
        o.quiet = true;
        (void)run_tfm(s, o);
        FAIL() << "the cold ktgm scene was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("tfm.gas_production"), std::string::npos) << e.what();
    }
}
