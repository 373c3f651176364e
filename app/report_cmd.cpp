#include "app/report_cmd.hpp"

#include <cstdio>
#include <filesystem>

#include "core/errors.hpp"

namespace bedwave::app {

int report_command(const std::string& dir) {
    if (!std::filesystem::exists(std::filesystem::path(dir) / "summary.json")) {
        throw InputError("report dir", '"' + dir + '"',
                         "a finished run directory containing summary.json");
    }
    // NOT IMPLEMENTED (issue 6): the comparison layer and the HTML report do not exist yet.
    std::fprintf(stderr,
                 "bedwave report: NOT IMPLEMENTED YET - the comparison report (issue 6) is not "
                 "part of this build; %s/summary.json and results.h5 hold the data\n",
                 dir.c_str());
    return 1;
}

}  // namespace bedwave::app
