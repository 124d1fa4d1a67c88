#pragma once
// MPI for `mpirun -np K graspmap generate ...`: ranks split the voxels like shards and rank 0
// merges. Without MPI support compiled in, or when not launched by mpirun, one rank of one.
#include <cstddef>
#include <string>
#include <vector>

namespace graspmap::app {

class Mpi {
 public:
  static Mpi& instance();
  /// Initialises MPI when this build has it and the process was started by an MPI launcher.
  void init(int* argc, char*** argv);
  void finalize();
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  /// Rank 0 receives every rank's bytes in rank order; the other ranks get an empty vector.
  [[nodiscard]] std::vector<std::string> gather(const std::string& bytes) const;
  [[nodiscard]] std::size_t sum(std::size_t value) const;
  /// True on every rank when `ok` is true on every rank; a collective: every rank calls it.
  [[nodiscard]] bool allTrue(bool ok) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  bool active_ = false;
};

}  // namespace graspmap::app
