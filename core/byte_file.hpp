// Whole files as bytes: the sweep's realization records, DEM checkpoints and the LAMMPS
// backend's restart files.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bedwave {

// RunError naming the path if the file cannot be opened or read.
std::vector<std::uint8_t> read_file_bytes(const std::string& path);

// Writes path.tmp, then renames it to path (a reader never sees half a file). RunError naming
// the path on failure.
void write_file_bytes_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes);

}  // namespace bedwave
