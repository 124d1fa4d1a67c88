#include "hull6.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace graspmap::grasp::detail {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Facet {
  std::array<int, 6> v{};   ///< vertices (column indices)
  std::array<int, 6> nb{};  ///< nb[k]: the facet across the ridge opposite v[k]
  Vec6 n = Vec6::Zero();    ///< outward unit normal
  double d = 0.0;           ///< n.x = d on the plane
  bool alive = true;
  int seen = -1;  ///< the insertion step that found it visible
};

/// Plane through the facet's 6 vertices, oriented away from `interior`; false when the vertices
/// are affinely dependent to within `degenerate` (smallest |R_kk| of the edge matrix's QR).
bool setPlane(const std::vector<Vec6>& P, Facet& f, const Vec6& interior, double degenerate) {
  Eigen::Matrix<double, 6, 5> A;
  for (int k = 1; k < 6; ++k)
    A.col(k - 1) = P[static_cast<std::size_t>(f.v[static_cast<std::size_t>(k)])] - P[static_cast<std::size_t>(f.v[0])];
  const Eigen::HouseholderQR<Eigen::Matrix<double, 6, 5>> qr(A);
  for (int k = 0; k < 5; ++k)
    if (!(std::abs(qr.matrixQR()(k, k)) > degenerate)) return false;
  f.n = qr.householderQ() * Vec6::Unit(5);  // orthogonal to every edge: the plane's normal
  f.d = f.n.dot(P[static_cast<std::size_t>(f.v[0])]);
  if (f.n.dot(interior) > f.d) {
    f.n = -f.n;
    f.d = -f.d;
  }
  return true;
}

/// The plane through a horizon ridge and the new point x, by rotating the visible facet f's plane
/// about the ridge (both planes contain the ridge, so the new normal lies in span(n_f, n_g) of f and
/// its hidden neighbour g: n ~ (n_g.(x - r)) n_f - (n_f.(x - r)) n_g for a ridge vertex r). Six
/// times cheaper than a QR of the edges; accepted only when well conditioned and when every vertex
/// lies on the result to rounding, otherwise the QR decides (setPlane).
bool rotatePlane(const std::vector<Vec6>& P, const Facet& f, const Facet& g, Facet& h, std::size_t slot,
                 const Vec6& interior, double thin, double eps) {
  const Vec6& x = P[static_cast<std::size_t>(h.v[slot])];
  const Vec6& r = P[static_cast<std::size_t>(h.v[slot == 0 ? 1 : 0])];
  const double a = g.n.dot(x - r), b = f.n.dot(x - r);  // a <= ~0 (x beneath g), b > 0 (x beyond f)
  if (!(b > thin) || !(1.0 - std::abs(f.n.dot(g.n)) > 1e-6)) return setPlane(P, h, interior, thin);
  Vec6 n = a * f.n - b * g.n;
  const double len = n.norm();
  if (!(len > 0.0)) return setPlane(P, h, interior, thin);
  n /= len;
  const double d = n.dot(x);
  for (const int v : h.v)
    if (!(std::abs(n.dot(P[static_cast<std::size_t>(v)]) - d) <= 0.01 * eps)) return setPlane(P, h, interior, thin);
  h.n = n;
  h.d = d;
  if (h.n.dot(interior) > h.d) {
    h.n = -h.n;
    h.d = -h.d;
  }
  return true;
}

/// Moves v[k] to its place in the ascending order of the other vertices, its neighbour with it
/// (facets keep their vertices ascending, so a ridge's vertex set needs no sorting); returns the
/// new slot.
std::size_t placeSorted(Facet& h, std::size_t k) {
  while (k > 0 && h.v[k - 1] > h.v[k]) {
    std::swap(h.v[k - 1], h.v[k]);
    std::swap(h.nb[k - 1], h.nb[k]);
    --k;
  }
  while (k + 1 < 6 && h.v[k + 1] < h.v[k]) {
    std::swap(h.v[k + 1], h.v[k]);
    std::swap(h.nb[k + 1], h.nb[k]);
    ++k;
  }
  return k;
}

/// A ridge of the new facets in the pairing table: its 5 vertex indices (< 256, ascending) packed
/// in `key`, the facet and slot that saw it first (facet -1 once paired), valid when `stamp` is the
/// current insertion's.
struct Slot {
  std::uint64_t key = 0;
  std::uint64_t stamp = 0;
  int facet = 0, slot = 0;
};

}  // namespace

namespace {
/// Greedy initial simplex: the point farthest from the mean, then each time the point farthest
/// from the affine hull of those chosen. Null, or why there is none.
const char* initialSimplex(const std::vector<Vec6>& P, double thin, std::array<int, 7>& first) {
  const auto n = static_cast<int>(P.size());
  Vec6 mean = Vec6::Zero();
  for (const Vec6& p : P) mean += p;
  mean /= n;
  int i0 = 0;
  for (int i = 1; i < n; ++i)
    if ((P[static_cast<std::size_t>(i)] - mean).norm() > (P[static_cast<std::size_t>(i0)] - mean).norm()) i0 = i;
  first[0] = i0;
  std::vector<Vec6> basis;
  for (int t = 1; t < 7; ++t) {
    int best = -1;
    double best_dist = -1.0;
    Vec6 best_r = Vec6::Zero();
    for (int i = 0; i < n; ++i) {
      Vec6 r = P[static_cast<std::size_t>(i)] - P[static_cast<std::size_t>(i0)];
      for (const Vec6& b : basis) r -= b.dot(r) * b;
      const double dist = r.norm();
      if (dist > best_dist) {
        best_dist = dist;
        best = i;
        best_r = r;
      }
    }
    if (!(best_dist > thin)) return "the points span fewer than 6 dimensions";
    first[static_cast<std::size_t>(t)] = best;
    basis.push_back(best_r / best_dist);
  }
  return nullptr;
}

/// The initial simplex's 7 facets: facet j omits first[j]; across the ridge that also omits
/// first[m] lies facet m.
const char* simplexFacets(const std::vector<Vec6>& P, const std::array<int, 7>& first, const Vec6& interior,
                          double thin, std::vector<Facet>& F) {
  for (int j = 0; j < 7; ++j) {
    Facet f;
    int k = 0;
    for (int m = 0; m < 7; ++m) {
      if (m == j) continue;
      f.v[static_cast<std::size_t>(k)] = first[static_cast<std::size_t>(m)];
      f.nb[static_cast<std::size_t>(k)] = m;
      ++k;
    }
    if (!setPlane(P, f, interior, thin)) return "degenerate initial simplex";
    for (std::size_t a = 1; a < 6; ++a)  // insertion sort, neighbours along
      for (std::size_t b = a; b > 0 && f.v[b - 1] > f.v[b]; --b) {
        std::swap(f.v[b - 1], f.v[b]);
        std::swap(f.nb[b - 1], f.nb[b]);
      }
    F.push_back(f);
  }
  return nullptr;
}

/// One new facet per horizon ridge of the facets visible from point p (a visible facet's ridge
/// whose other facet is not visible: `seen` marks the visible ones), linked to the hidden side.
const char* coneOverHorizon(const std::vector<Vec6>& P, int p, const std::vector<int>& visible, const Vec6& interior,
                            double thin, double eps, std::vector<Facet>& F, std::vector<int>& fresh) {
  fresh.clear();
  for (const int f : visible) {
    for (std::size_t k = 0; k < 6; ++k) {
      const int g = F[static_cast<std::size_t>(f)].nb[k];
      if (F[static_cast<std::size_t>(g)].seen == p) continue;
      Facet h;
      h.v = F[static_cast<std::size_t>(f)].v;
      h.v[k] = p;
      h.nb.fill(-1);
      h.nb[k] = g;
      if (!rotatePlane(P, F[static_cast<std::size_t>(f)], F[static_cast<std::size_t>(g)], h, k, interior, thin, eps))
        return "degenerate new facet";
      placeSorted(h, k);
      const int hi = static_cast<int>(F.size());
      if (hi >= (1 << 21)) return "too many facets";
      Facet& gf = F[static_cast<std::size_t>(g)];
      bool linked = false;
      for (std::size_t s = 0; s < 6 && !linked; ++s)
        if (gf.nb[s] == f) {
          gf.nb[s] = hi;
          linked = true;
        }
      if (!linked) return "inconsistent neighbours";
      F.push_back(h);
      fresh.push_back(hi);
    }
  }
  return nullptr;
}

/// The new facets meet each other across the ridges that contain p: paired by the ridge's vertex
/// set in an open-addressing table (each ridge exactly twice).
const char* pairNewFacets(int p, const std::vector<int>& fresh, std::vector<Facet>& F, std::vector<Slot>& table,
                          std::uint64_t& stamp) {
  const std::size_t need = 5 * fresh.size();
  std::size_t cap = 64;
  while (cap < 2 * need) cap *= 2;
  if (table.size() < cap) table.assign(cap, Slot{});
  ++stamp;
  const std::size_t mask = cap - 1;
  std::size_t paired = 0;
  for (const int h : fresh) {
    const Facet& hf = F[static_cast<std::size_t>(h)];
    for (std::size_t j = 0; j < 6; ++j) {
      if (hf.v[j] == p) continue;
      std::uint64_t key = 0;  // the other five, ascending
      for (std::size_t k = 0; k < 6; ++k)
        if (k != j) key = (key << 8) | static_cast<std::uint64_t>(hf.v[k]);
      std::size_t at = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 40) & mask;
      while (table[at].stamp == stamp && table[at].key != key) at = (at + 1) & mask;
      Slot& e = table[at];
      if (e.stamp != stamp) {
        e = {key, stamp, h, static_cast<int>(j)};
      } else if (e.facet >= 0) {
        F[static_cast<std::size_t>(e.facet)].nb[static_cast<std::size_t>(e.slot)] = h;
        F[static_cast<std::size_t>(h)].nb[j] = e.facet;
        e.facet = -1;  // paired; a third sighting is an error
        ++paired;
      } else {
        return "a ridge of the new facets is shared by more than two";
      }
    }
  }
  return 2 * paired == need ? nullptr : "the new facets do not pair up";
}

/// Verification — a closed surface of simplices, every point beneath every facet — and the live
/// facets into `out` (reusing its vectors).
const char* emitVerified(const std::vector<Vec6>& P, const std::vector<Facet>& F, double eps,
                         std::vector<HullFacet>& out) {
  std::size_t count = 0;
  for (const Facet& fc : F) {
    if (!fc.alive) continue;
    for (const int g : fc.nb)
      if (g < 0 || !F[static_cast<std::size_t>(g)].alive) return "open surface";
    for (const Vec6& x : P)
      if (fc.n.dot(x) - fc.d > eps) return "a point lies above a facet";
    if (count == out.size()) out.emplace_back();
    HullFacet& h = out[count++];
    h.normal = fc.n;
    h.distance = fc.d;
    h.vertices.assign(fc.v.begin(), fc.v.end());
  }
  out.resize(count);
  return nullptr;
}

bool build(const WrenchSet& W, std::vector<HullFacet>& out, Hull6Stats& st) {
  const int n = static_cast<int>(W.cols());
  if (W.rows() != 6 || n < 7) {
    st.failure = "fewer than 7 points";
    return false;
  }
  if (n > 255) {
    st.failure = "more than 255 points";
    return false;
  }
  std::vector<Vec6> P(static_cast<std::size_t>(n));
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    P[static_cast<std::size_t>(i)] = W.col(i);
    scale = std::max(scale, W.col(i).cwiseAbs().maxCoeff());
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    st.failure = "no finite nonzero point";
    return false;
  }
  // Distances within `eps` of a plane are coplanar (far above rounding, ~1e-15 here, far below
  // any grasp's geometry); a simplex thinner than `thin` is degenerate.
  const double eps = 1e-11 * scale, thin = 1e-9 * scale;
  std::array<int, 7> first{};
  if ((st.failure = initialSimplex(P, thin, first)) != nullptr) return false;
  Vec6 interior = Vec6::Zero();
  for (const int i : first) interior += P[static_cast<std::size_t>(i)];
  interior /= 7.0;

  // Scratch kept per thread: no allocation once warm (the generator builds one hull per valid pose).
  thread_local std::vector<Facet> F;
  thread_local std::vector<int> visible, fresh, live;
  thread_local std::vector<Slot> table;
  thread_local std::uint64_t stamp = 0;
  F.clear();
  live.assign({0, 1, 2, 3, 4, 5, 6});
  if ((st.failure = simplexFacets(P, first, interior, thin, F)) != nullptr) return false;
  std::vector<char> used(static_cast<std::size_t>(n), 0);
  for (const int i : first) used[static_cast<std::size_t>(i)] = 1;
  for (int p = 0; p < n; ++p) {  // beneath-beyond, in index order
    if (used[static_cast<std::size_t>(p)]) continue;
    const Vec6& x = P[static_cast<std::size_t>(p)];
    visible.clear();
    for (const int f : live) {
      Facet& fc = F[static_cast<std::size_t>(f)];
      if (fc.n.dot(x) - fc.d > eps) {
        fc.seen = p;
        visible.push_back(f);
      }
    }
    if (visible.empty()) continue;  // inside or coplanar: not a vertex
    ++st.points_added;
    if ((st.failure = coneOverHorizon(P, p, visible, interior, thin, eps, F, fresh)) != nullptr) return false;
    if ((st.failure = pairNewFacets(p, fresh, F, table, stamp)) != nullptr) return false;
    for (const int f : visible) F[static_cast<std::size_t>(f)].alive = false;
    live.erase(std::remove_if(live.begin(), live.end(), [&](int f) { return !F[static_cast<std::size_t>(f)].alive; }),
               live.end());
    live.insert(live.end(), fresh.begin(), fresh.end());
  }
  if ((st.failure = emitVerified(P, F, eps, out)) != nullptr) return false;
  st.facets = static_cast<int>(out.size());
  return true;
}

}  // namespace

bool hull6(const WrenchSet& W, std::vector<HullFacet>& out, Hull6Stats* stats) {
  Hull6Stats local;
  Hull6Stats& st = stats ? *stats : local;
  st = {};
  const bool ok = build(W, out, st);
  if (!ok) out.clear();
  return ok;
}

}  // namespace graspmap::grasp::detail
