// Files and scratch directories for the tests: one copy instead of one per test file.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace test {

// The whole file, byte for byte ("" when it cannot be opened).
inline std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

// An empty directory TMPDIR/bedwave_<name>_<pid>: the pid keeps test processes of concurrent
// runs (ctest -j, other build directories) apart.
inline std::filesystem::path fresh_dir(const std::string& name) {
    namespace fs = std::filesystem;
    const fs::path d =
        fs::temp_directory_path() / ("bedwave_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

}  // namespace test
