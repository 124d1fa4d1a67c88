#include "graspmap/core/distance_transform.hpp"

#include <algorithm>
#include <limits>

#include "graspmap/core/error.hpp"

namespace graspmap {

namespace {

constexpr std::int64_t kNone = -1;

/// One 1D pass: f[q] = squared distance so far at site q (or none), site carries src[q]. Writes
/// the lower envelope min_q f[q] + (p - q)^2 and its site's src for every p.
struct Pass {
  std::vector<std::int64_t> v;  // sites of the envelope
  std::vector<double> z;        // boundaries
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

DistanceTransform exactDistanceTransform(int nx, int ny, int nz, const std::vector<char>& site) {
  if (nx <= 0 || ny <= 0 || nz <= 0) throw InputError("distance transform: grid dimensions must be positive");
  const std::size_t N = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  if (site.size() != N) throw InputError("distance transform: the site mask does not match the grid");
  DistanceTransform t;
  t.distance2.assign(N, kNone);
  t.nearest.assign(N, kNone);
  for (std::size_t i = 0; i < N; ++i)
    if (site[i]) {
      t.distance2[i] = 0;
      t.nearest[i] = static_cast<std::int64_t>(i);
    }
  Pass pass;
  const int nmax = std::max({nx, ny, nz});
  std::vector<std::int64_t> f(static_cast<std::size_t>(nmax)), s(static_cast<std::size_t>(nmax)),
      of(static_cast<std::size_t>(nmax)), os(static_cast<std::size_t>(nmax));
  const int n[3] = {nx, ny, nz};
  const std::size_t stride[3] = {1, static_cast<std::size_t>(nx),
                                 static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)};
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

}  // namespace graspmap
