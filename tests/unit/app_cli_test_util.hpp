// Runs the bedwave binary of this build with arguments (stderr joined to stdout) and returns
// its exit code and output: for the command-line tests.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace test {

struct CliOut {
    int code;
    std::string text;
};

inline CliOut run_bedwave(const std::string& args) {
    const std::string cmd = std::string(BEDWAVE_BINARY) + " " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string text;
    std::array<char, 4096> buf{};
    while (p && fgets(buf.data(), buf.size(), p)) text += buf.data();
    const int status = p ? pclose(p) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

}  // namespace test
