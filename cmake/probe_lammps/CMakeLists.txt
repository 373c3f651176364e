# Probe project: does the installed LAMMPS CMake package load? Debian's liblammps-dev ships a
# config whose imported target LAMMPS::lmp needs /usr/bin/lmp from the separate `lammps` package;
# without it, find_package(LAMMPS) stops the whole configure with a fatal error that QUIET does
# not silence. bedwave therefore loads the package here first, in a child configure, and only
# loads it in the real build when this succeeds (dem_lammps/CMakeLists.txt).
cmake_minimum_required(VERSION 3.25)
project(bedwave_probe_lammps LANGUAGES C CXX)
find_package(LAMMPS CONFIG REQUIRED)
if(NOT TARGET LAMMPS::lammps)
  message(FATAL_ERROR "the LAMMPS package defines no LAMMPS::lammps target")
endif()
