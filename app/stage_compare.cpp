// Stage "compare": KTGM against the DEM's averaged profiles, per branch (SPEC section 5):
// /compare/... in results.h5 and "compare" in summary.json. The profiles come from this run's
// dem stage or from compare.input (any results.h5 with /dem/profiles).
#include "app/stage_impl.hpp"
#include "closures/scalar.hpp"
#include "compare/analysis.hpp"
#include "core/errors.hpp"

namespace bedwave::app {

void stage_compare(StageContext& ctx) {
    const std::string own = (ctx.out / "results.h5").string();
    const std::string input = ctx.scene.compare.input.empty() ? own : ctx.scene.compare.input;
    compare::DemProfiles prof;
    compare::CompareOptions opt;
    {
        // HDF5 refuses a second handle on a file open for writing: close ours while reading.
        const bool same = input == own;
        if (same) ctx.results.close();
        prof = compare::read_dem_profiles(input);
        opt = compare::options_from_scene(ctx.scene);
        if (!ctx.scene.compare.input.empty()) {
            // The DEM's own restitution: the comparison is of that DEM run.
            opt.restitution = compare::options_from_results(input).restitution;
        }
        if (same) ctx.results.open(own, H5Mode::ReadWrite);
    }
    compare::CompareResult res;
    try {
        res = compare::analyse(prof, opt);
    } catch (const closures::DomainError& e) {
        throw InputError("compare.g0_models", "", std::string("known g0 models: ") + e.what());
    }
    compare::write_compare(ctx.results, res);
    ctx.results.flush();
    ctx.summary["compare"] = compare::compare_summary(res);
    ctx.summary["compare"]["input"] = input;
}

}  // namespace bedwave::app
