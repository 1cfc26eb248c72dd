// SPDX-License-Identifier: MIT
// MPI start-up and the gather of a sweep's outcomes (mpi_ranks.hpp), on the MPI C API.
#include "pipeline/commands/mpi_ranks.hpp"

// The C API only: OpenMPI's mpi.h pulls in its deprecated C++ bindings (libmpi_cxx) otherwise.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace admix::pipeline::mpi {
namespace {

bool g_started = false;
int g_rank = 0, g_size = 1;

void finalize_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

template <class T>
void put(std::vector<char>& out, const T& v) {
  const auto* p = reinterpret_cast<const char*>(&v);
  out.insert(out.end(), p, p + sizeof v);
}

}  // namespace

bool start_if_launched() {
  if (g_started) return true;
  // OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMIx launchers (srun --mpi=pmix) set PMIX_RANK.
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMIX_RANK")) return false;
  int provided = 0;
  // Impacts run on OpenMP threads; only the main thread calls MPI.
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_started = true;
  std::atexit(finalize_at_exit);
  return true;
}

int rank() { return g_rank; }
int size() { return g_size; }
bool active() { return g_started && g_size > 1; }

void abort_all(int code) {
  if (active()) MPI_Abort(MPI_COMM_WORLD, code);
}

std::map<std::int64_t, std::vector<std::uint8_t>> gather(const std::map<std::int64_t, std::vector<std::uint8_t>>& mine) {
  if (!active()) return mine;
  std::vector<char> send;
  for (const auto& [task, bytes] : mine) {
    put(send, task);
    put(send, static_cast<std::uint64_t>(bytes.size()));
    send.insert(send.end(), bytes.begin(), bytes.end());
  }
  if (send.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a rank's outcomes exceed 2 GiB; use more ranks or --shard");
  const int n = static_cast<int>(send.size());
  std::vector<int> counts(static_cast<std::size_t>(g_size)), displs(static_cast<std::size_t>(g_size));
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<char> recv;
  if (g_rank == 0) {
    long long total = 0;
    for (int r = 0; r < g_size; ++r) {
      displs[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += counts[static_cast<std::size_t>(r)];
    }
    if (total > std::numeric_limits<int>::max()) throw std::runtime_error("MPI: the sweep's outcomes exceed 2 GiB; use --shard");
    recv.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(send.data(), n, MPI_CHAR, recv.data(), counts.data(), displs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::map<std::int64_t, std::vector<std::uint8_t>> all;
  std::size_t at = 0;
  while (at < recv.size()) {
    std::int64_t task = 0;
    std::uint64_t len = 0;
    std::memcpy(&task, recv.data() + at, sizeof task);
    std::memcpy(&len, recv.data() + at + sizeof task, sizeof len);
    at += sizeof task + sizeof len;
    all[task].assign(recv.begin() + static_cast<std::ptrdiff_t>(at), recv.begin() + static_cast<std::ptrdiff_t>(at + len));
    at += static_cast<std::size_t>(len);
  }
  return all;
}

}  // namespace admix::pipeline::mpi
