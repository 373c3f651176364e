// One LAMMPS instance opened through the C library interface on an MPI communicator, with
// errors turned into RunError. Internal to dem_lammps/ (needs the LAMMPS and MPI headers).
#pragma once

#if defined(BEDWAVE_HAVE_LAMMPS)

#include <mpi.h>

#include <string>

namespace bedwave::dem {

// Initialises MPI once if nobody has (PETSc or the app may have: then it only queries), and
// registers MPI_Finalize at exit in that case. Whoever initialises MPI first finalises it.
void ensure_mpi_initialized();

class LammpsInstance {
  public:
    // Opens LAMMPS on comm with no log file, no screen output and no citation reminder.
    explicit LammpsInstance(MPI_Comm comm);
    ~LammpsInstance();
    LammpsInstance(const LammpsInstance&) = delete;
    LammpsInstance& operator=(const LammpsInstance&) = delete;

    // One input-script command / several lines; a LAMMPS error becomes a RunError that quotes
    // LAMMPS's message and the command.
    void command(const std::string& line);
    void commands(const std::string& lines);

    void* handle() const { return lmp_; }
    MPI_Comm comm() const { return comm_; }
    int rank() const { return rank_; }
    int size() const { return size_; }

  private:
    void check(const std::string& what);
    void* lmp_ = nullptr;
    MPI_Comm comm_ = MPI_COMM_NULL;
    int rank_ = 0, size_ = 1;
};

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
