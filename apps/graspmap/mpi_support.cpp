#include "mpi_support.hpp"

#include <cstdlib>
#include <stdexcept>

#ifdef GRASPMAP_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only (no deprecated C++ bindings to link)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace graspmap::app {

Mpi& Mpi::instance() {
  static Mpi m;
  return m;
}

void Mpi::init(int* argc, char*** argv) {
#ifdef GRASPMAP_HAVE_MPI
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
  if (!launched) return;
  MPI_Init(argc, argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  active_ = true;
#else
  (void)argc;
  (void)argv;
#endif
}

void Mpi::finalize() {
#ifdef GRASPMAP_HAVE_MPI
  if (active_) MPI_Finalize();
#endif
  active_ = false;
}

std::vector<std::string> Mpi::gather(const std::string& bytes) const {
  if (size_ == 1) return {bytes};
#ifdef GRASPMAP_HAVE_MPI
  if (bytes.size() > static_cast<std::size_t>(1) << 30) throw std::runtime_error("MPI gather: shard larger than 1 GiB");
  int len = static_cast<int>(bytes.size());
  std::vector<int> lens(static_cast<std::size_t>(size_)), offs(static_cast<std::size_t>(size_));
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank_ == 0) {
    long long total = 0;
    for (int r = 0; r < size_; ++r) {
      offs[static_cast<std::size_t>(r)] = static_cast<int>(total);
      total += lens[static_cast<std::size_t>(r)];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(bytes.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (rank_ == 0)
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<std::size_t>(offs[static_cast<std::size_t>(r)]),
                               static_cast<std::size_t>(lens[static_cast<std::size_t>(r)])));
  return out;
#else
  return {bytes};
#endif
}

std::size_t Mpi::sum(std::size_t value) const {
  if (size_ == 1) return value;
#ifdef GRASPMAP_HAVE_MPI
  unsigned long long v = value, total = 0;
  MPI_Reduce(&v, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
  return static_cast<std::size_t>(total);
#else
  return value;
#endif
}

bool Mpi::allTrue(bool ok) const {
  if (size_ == 1) return ok;
#ifdef GRASPMAP_HAVE_MPI
  int v = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&v, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return all != 0;
#else
  return ok;
#endif
}

}  // namespace graspmap::app
