// Stages whose libraries are not wired into the command line yet. Each says so loudly and
// fails the run (exit 1) rather than pretending: see the project's open issues.
#include "app/stage_impl.hpp"
#include "core/errors.hpp"

namespace bedwave::app {

void stage_report(StageContext&) {
    throw RunError("NOT IMPLEMENTED YET: the report (issue 6) is not in this build");
}

}  // namespace bedwave::app
