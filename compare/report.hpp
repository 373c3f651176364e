// The comparison report of a finished run directory (issue 6, report part): DIR/report.md,
// DIR/report.html (self-contained: every figure inlined as SVG text) and DIR/figures/*.svg,
// *.png drawn by gnuplot. Only sections for what ran (dem profiles, compare) are written.
//
// Sections: Run (scene, version, stages, stage wall times), DEM wave (summary dem.wave keys),
// Comparison with KTGM (discrepancy metrics per branch and g0 model, fits with +- 1 sigma and
// chi2/dof), Figures. Figures (one gnuplot script figures/<name>.gp each, data in <name>.dat):
// profile_{phi,u_z,T,pressure}, normal_stresses, temperature_tensor, T_vs_phi,
// pressure_vs_phi, reduced_pressure_vs_phi, dudz_over_sqrtT, rdf_factor_vs_phi,
// mu_s_over_sqrtT, mu_b_over_sqrtT; each only if its data are in results.h5.
//
// PARTIAL (said loudly): no TFM section or figures yet (the tfm / stability / continuation
// data are not reported), and the inline SVGs reuse gnuplot's element ids (gpPt0 ...) across
// figures: identical definitions, so browsers draw them right, but the HTML is not strictly
// id-unique.
#pragma once

#include <string>
#include <vector>

namespace bedwave::compare {

struct ReportResult {
    bool gnuplot_found = false;
    std::vector<std::string> figures;  // names (without extension) written to DIR/figures
    std::vector<std::string> sections; // headings, in document order
};

// What to write ([report] formats and png in the scene; `bedwave report DIR` writes all).
struct ReportOptions {
    bool html = true, markdown = true;
    bool png = true;  // DIR/figures/*.png besides the *.svg the HTML inlines
};

// Writes the report of run directory `dir`. InputError (exit 2) naming the directory if it has
// no summary.json. A missing gnuplot is not an error: the report then says it has no figures.
ReportResult write_report(const std::string& dir, const ReportOptions& options = {});

// HTML text escaping (& < > " ').
std::string html_escape(const std::string& s);

}  // namespace bedwave::compare
