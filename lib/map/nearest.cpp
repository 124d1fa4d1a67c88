#include "graspmap/map/nearest.hpp"

#include <algorithm>
#include <limits>

#include "graspmap/core/error.hpp"

namespace graspmap::map {

namespace {

constexpr std::int64_t kNone = -1;

void checkInput(const GridDims& dims, const std::vector<char>& valid) {
  if (dims.nx <= 0 || dims.ny <= 0 || dims.nz <= 0) throw InputError("grid dimensions must be positive");
  if (valid.size() != dims.size()) throw InputError("valid mask size does not match the grid");
}

/// One 1D pass: f[q] = squared distance so far at site q (or none), site carries src[q]. Writes
/// the lower envelope min_q f[q] + (p - q)^2 and its site's src for every p.
struct Pass {
  std::vector<std::int64_t> v;   // sites of the envelope
  std::vector<double> z;         // boundaries
  void run(int n, const std::int64_t* f, const std::int64_t* src, std::int64_t* out_f, std::int64_t* out_src) {
    v.resize(static_cast<std::size_t>(n));
    z.resize(static_cast<std::size_t>(n) + 1);
    int k = -1;
    for (int q = 0; q < n; ++q) {
      if (f[q] < 0) continue;
      const double fq = static_cast<double>(f[q]) + static_cast<double>(q) * q;
      double s = -std::numeric_limits<double>::infinity();
      while (k >= 0) {
        const auto r = v[static_cast<std::size_t>(k)];
        s = (fq - (static_cast<double>(f[r]) + static_cast<double>(r) * r)) / (2.0 * (q - static_cast<double>(r)));
        if (s <= z[static_cast<std::size_t>(k)]) {
          --k;
        } else {
          break;
        }
      }
      ++k;
      v[static_cast<std::size_t>(k)] = q;
      z[static_cast<std::size_t>(k)] = k == 0 ? -std::numeric_limits<double>::infinity() : s;
      z[static_cast<std::size_t>(k) + 1] = std::numeric_limits<double>::infinity();
    }
    if (k < 0) {
      for (int p = 0; p < n; ++p) {
        out_f[p] = kNone;
        out_src[p] = kNone;
      }
      return;
    }
    int j = 0;
    for (int p = 0; p < n; ++p) {
      while (z[static_cast<std::size_t>(j) + 1] < p) ++j;
      const auto q = v[static_cast<std::size_t>(j)];
      out_f[p] = f[q] + (p - q) * (p - q);
      out_src[p] = src[q];
    }
  }
};

}  // namespace

NearestTable nearestValidEdt(const GridDims& dims, const std::vector<char>& valid) {
  checkInput(dims, valid);
  const std::size_t N = dims.size();
  NearestTable t;
  t.distance2.assign(N, kNone);
  t.nearest.assign(N, kNone);
  for (std::size_t i = 0; i < N; ++i)
    if (valid[i]) {
      t.distance2[i] = 0;
      t.nearest[i] = static_cast<std::int64_t>(i);
    }
  Pass pass;
  const int nmax = std::max({dims.nx, dims.ny, dims.nz});
  std::vector<std::int64_t> f(static_cast<std::size_t>(nmax)), s(static_cast<std::size_t>(nmax)),
      of(static_cast<std::size_t>(nmax)), os(static_cast<std::size_t>(nmax));
  const int n[3] = {dims.nx, dims.ny, dims.nz};
  const std::size_t stride[3] = {1, static_cast<std::size_t>(dims.nx),
                                 static_cast<std::size_t>(dims.nx) * static_cast<std::size_t>(dims.ny)};
  for (int axis = 0; axis < 3; ++axis) {
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int u = 0; u < n[a1]; ++u)
      for (int w = 0; w < n[a2]; ++w) {
        const std::size_t base = static_cast<std::size_t>(u) * stride[a1] + static_cast<std::size_t>(w) * stride[a2];
        for (int q = 0; q < n[axis]; ++q) {
          const std::size_t idx = base + static_cast<std::size_t>(q) * stride[axis];
          f[static_cast<std::size_t>(q)] = t.distance2[idx];
          s[static_cast<std::size_t>(q)] = t.nearest[idx];
        }
        pass.run(n[axis], f.data(), s.data(), of.data(), os.data());
        for (int q = 0; q < n[axis]; ++q) {
          const std::size_t idx = base + static_cast<std::size_t>(q) * stride[axis];
          t.distance2[idx] = of[static_cast<std::size_t>(q)];
          t.nearest[idx] = os[static_cast<std::size_t>(q)];
        }
      }
  }
  return t;
}

NearestTable nearestValidBrute(const GridDims& dims, const std::vector<char>& valid) {
  checkInput(dims, valid);
  const std::size_t N = dims.size();
  std::vector<std::size_t> sites;
  for (std::size_t i = 0; i < N; ++i)
    if (valid[i]) sites.push_back(i);
  NearestTable t;
  t.distance2.assign(N, kNone);
  t.nearest.assign(N, kNone);
  for (std::size_t i = 0; i < N; ++i) {
    const auto a = dims.ijk(i);
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (const auto s : sites) {
      const auto b = dims.ijk(s);
      const std::int64_t dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
      const std::int64_t d = dx * dx + dy * dy + dz * dz;
      if (d < best) {
        best = d;
        t.nearest[i] = static_cast<std::int64_t>(s);
      }
    }
    if (!sites.empty()) t.distance2[i] = best;
  }
  return t;
}

}  // namespace graspmap::map
