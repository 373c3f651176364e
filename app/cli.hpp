// The `bedwave` command line: parse, call, print. Exit codes: 0 success, 2 bad input
// (InputError, bad options), 1 a run that failed or stopped early (RunError).
#pragma once

namespace bedwave::app {
int main(int argc, char** argv);
}
