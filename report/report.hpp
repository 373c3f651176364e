// The comparison report of a finished run directory (issue 6, report part): DIR/report.md,
// DIR/report.html (self-contained: every figure inlined as SVG text, a table of contents with
// in-page anchors) and DIR/figures/*.svg, *.png drawn by gnuplot. Only sections for what ran.
//
// Sections (docs/report.md): Verdict (report/headline.hpp: the DEM wave ± standard errors,
// KTGM's linear stability per g0 model, the best and worst g0 model per branch and quantity,
// the claims of SPEC 8 with their verdicts), The wave (the stacked figure `wave`), KTGM on the
// branches (T_vs_phi, pressure_vs_phi, reduced_pressure_vs_phi, g_contact_vs_phi,
// mu_s_over_sqrtT, mu_b_over_sqrtT, mu_b_over_mu_s: DEM points with standard errors and the
// KTGM curve of every g0 model; report_figures.cpp), Standard errors, Comparison with KTGM
// (metrics and fits), the stress analyses when they apply (report_stresses.cpp: Normal-stress
// difference against the Burnett estimate (burnett_estimate), Normal-stress differences
// (normal_stress_differences; shear_viscosity for a sheared bed), Tensile strength of the
// cohesive bed (tensile_pressure)), Profiles and more figures (profile_{phi,u_z,T,pressure},
// normal_stresses, temperature_tensor, dudz_over_sqrtT, rdf_factor_vs_phi), then, when present
// (report_tfm.cpp): Two-fluid model (tfm stage: final phi profile tfm_phi_final, wave table),
// Two-fluid stability (tfm_growth_rate, tfm_phase_speed: s(k)), Two-fluid continuation
// (continuation_{amplitude,speed,plateau}_vs_lambda with the DEM point on the same axes),
// Two-fluid work-precision (the tfm stage's grid study /tfm/work_precision/<integrator>/{wall_s,
// l1_error}: tfm_work_precision; its tolerance study /tfm/work_precision_tolerance/<label>/*:
// tfm_work_precision_tolerance, one curve per integrator, and a table of the runs), and Closed
// loop (closed_loop_phi_<set kind>: phi profiles of each closure set vs the DEM profile, and
// the outcome table); DEM wave and Run (key/value tables); Tables (every non-headline table,
// collapsed, each also figures/<name>.csv).
// Each figure: one gnuplot script figures/<name>.gp with its data in <name>.dat.
// Every number shown comes from summary.json or results.h5, which hold both.
//
// A sweep directory (DIR/sweep.json, or DIR/<i>_<label>/ subdirectories with summary.json and
// no DIR/summary.json) gets the sweep report (report_sweep.cpp): a table of the points with
// their status, wave and comparison numbers and links to the points' own reports (when they
// exist), and the cross-point figures of the paper with every point on the same axes.
#pragma once

#include <string>
#include <vector>

namespace bedwave::report {

struct ReportResult {
    bool gnuplot_found = false;
    std::vector<std::string> figures;   // names (without extension) written to DIR/figures
    std::vector<std::string> sections;  // headings, in document order
    // check_report_references() of the written HTML (empty: every reference resolves).
    std::vector<std::string> reference_problems;
    std::size_t points = 0;  // sweep report: points found
};

// What to write ([report] formats and png in the scene; `bedwave report DIR` writes all).
struct ReportOptions {
    bool html = true, markdown = true;
    bool png = true;  // DIR/figures/*.png besides the *.svg the HTML inlines
    // Sweep reports: run directories of two-fluid continuations (/tfm/continuation in their
    // results.h5, phi_avg from their stored scene) whose branches are drawn beside the sweep's
    // DEM wave numbers against the wavelength (`bedwave report DIR --branches RUN ...`; the
    // amps set against cases/tfm/isothermal-05X). InputError naming the directory if one has
    // no continuation.
    std::vector<std::string> branches;
};

// Writes the report of run directory `dir`. InputError (exit 2) naming the directory if it has
// no summary.json. A missing gnuplot is not an error: the report then says it has no figures.
ReportResult write_report(const std::string& dir, const ReportOptions& options = {});

// True when dir has no summary.json but a sweep.json or <i>_<label>/summary.json points.
bool is_sweep_dir(const std::string& dir);
// The sweep report of dir (see above); InputError if dir has no points.
ReportResult write_sweep_report(const std::string& dir, const ReportOptions& options = {});

// Broken-reference check of dir/report.html and dir/report.md (no browser needed): every
// href / xlink:href "#id" names an id of the page, every other href is a relative path of an
// existing file, no src= attribute and no external URL (http:, https:, //, file:) outside the
// SVG namespace declarations, every inlined <svg> is balanced (as many </svg>, properly nested
// elements opened and closed: XML-ish), and every figure report.md lists exists as
// dir/figures/<name>.svg and .png. Returns one message per problem (empty: clean).
// png_required = false skips the PNG part (report.png = false).
std::vector<std::string> check_report_references(const std::string& dir, bool png_required = true);

// HTML text escaping (& < > " ').
std::string html_escape(const std::string& s);

}  // namespace bedwave::report
