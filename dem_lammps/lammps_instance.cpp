#include "dem_lammps/lammps_instance.hpp"

#if defined(BEDWAVE_HAVE_LAMMPS)

#define LAMMPS_LIB_MPI 1
#include <library.h>

#include <cstdlib>
#include <vector>

#include "core/errors.hpp"

namespace bedwave::dem {

namespace {
void finalize_mpi() {
    int fin = 0;
    MPI_Finalized(&fin);
    if (!fin) MPI_Finalize();
}
}  // namespace

void ensure_mpi_initialized() {
    int init = 0;
    MPI_Initialized(&init);
    if (init) return;
    int fin = 0;
    MPI_Finalized(&fin);
    if (fin) throw RunError("LAMMPS backend: MPI was finalized already and cannot be restarted");
    int provided = 0;
    // FUNNELED: only the main thread calls MPI (the same level as pipeline/mpi_env.cpp).
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw RunError("LAMMPS backend: MPI_Init_thread failed");
    std::atexit(finalize_mpi);
}

LammpsInstance::LammpsInstance(MPI_Comm comm) {
    ensure_mpi_initialized();
    MPI_Comm_dup(comm, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    std::string args[] = {"bedwave", "-log", "none", "-screen", "none", "-nocite"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    lmp_ = lammps_open(static_cast<int>(argv.size()), argv.data(), comm_, nullptr);
    try {
        if (lmp_ == nullptr) throw RunError("LAMMPS backend: lammps_open failed");
        check("lammps_open");
    } catch (...) {
        // The destructor does not run for a constructor that throws.
        if (lmp_) lammps_close(lmp_);
        MPI_Comm_free(&comm_);
        throw;
    }
}

LammpsInstance::~LammpsInstance() {
    if (lmp_) lammps_close(lmp_);
    if (comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

void LammpsInstance::check(const std::string& what) {
    if (lammps_has_error(lmp_) == 0) return;
    char buf[2048] = {0};
    lammps_get_last_error_message(lmp_, buf, static_cast<int>(sizeof buf));
    throw RunError("LAMMPS error in '" + what + "': " + buf);
}

void LammpsInstance::command(const std::string& line) {
    lammps_command(lmp_, line.c_str());
    check(line);
}

void LammpsInstance::commands(const std::string& lines) {
    lammps_commands_string(lmp_, lines.c_str());
    check(lines.substr(0, lines.find('\n')) + " ...");
}

}  // namespace bedwave::dem

#endif  // BEDWAVE_HAVE_LAMMPS
