// SPDX-License-Identifier: MIT
// MPI for sweeps (`mpirun -n K admix impact CONFIG`): the ranks share the impacts, rank 0 gathers
// their outcomes and writes the one result. MPI starts only when the process was launched by
// mpirun (OpenMPI and PMIx name the rank in the environment); a binary started without it never
// touches MPI and runs as one process.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

namespace admix::pipeline::mpi {

// Starts MPI when launched by mpirun (once; MPI_Finalize at exit). Returns whether it did.
bool start_if_launched();
// This process's rank and the number of ranks (0 and 1 without mpirun).
int rank();
int size();
bool active();  // more than one rank
// Ends every rank after an error on one (MPI_Abort); does nothing without MPI.
void abort_all(int code);

// Every rank's finished tasks (task -> outcome bytes) at rank 0, in one map; the others get an
// empty map. Collective: every rank calls it once.
std::map<std::int64_t, std::vector<std::uint8_t>> gather(const std::map<std::int64_t, std::vector<std::uint8_t>>& mine);

}  // namespace admix::pipeline::mpi
