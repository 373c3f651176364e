// The few lines a finished run prints on stdout: is there a wave, its speed, amplitude and
// plateau with their standard errors, what the errors rest on, and where the report is. Read
// from OUT/summary.json, so it shows what the files hold.
#pragma once

#include <filesystem>
#include <string>

namespace bedwave::pipeline {

// The headline of a run directory ("" when its summary has nothing to headline).
std::string headline(const std::filesystem::path& out_dir);

}  // namespace bedwave::pipeline
