#include "graspmap/object/cylinder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "graspmap/core/error.hpp"
#include "graspmap/core/geometry.hpp"

namespace graspmap::object {

void horizontalBasis(const Eigen::Vector3d& g, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d up = -g.normalized();
  // The coordinate axis a least aligned with `up`, as the contact tangent basis, but e1 = a x up:
  // the opposite of the tangent basis's n x a (the fixture's on-axis direction uses this order too).
  e1 = leastAlignedPerpendicular(up, CrossOrder::AxisThenVector);
  e2 = up.cross(e1);
}

namespace {

/// Largest-volume cylinder over a profile R[k] (radius per slice) whose slice interval contains
/// slice k0. Slices span [lo + k d, lo + (k+1) d] in height relative to p_cm.
InscribedCylinder bestCylinder(const std::vector<double>& R, double lo, double hi) {
  InscribedCylinder cyl;
  cyl.object_top = hi;
  cyl.object_bottom = -lo;
  const int n = static_cast<int>(R.size());
  const double d = (hi - lo) / n;
  int k0 = static_cast<int>(std::floor((0.0 - lo) / d));
  k0 = std::clamp(k0, 0, n - 1);
  if (!(hi > 0.0) || !(lo < 0.0) || R[k0] <= 0.0) return cyl;  // axis misses the object at p_cm
  double best = -1.0;
  for (int i = k0; i >= 0; --i) {
    double rmin = std::numeric_limits<double>::infinity();
    for (int k = i; k <= k0; ++k) rmin = std::min(rmin, R[k]);
    if (rmin <= 0.0) break;
    for (int j = k0; j < n; ++j) {
      rmin = std::min(rmin, R[j]);
      if (rmin <= 0.0) break;
      const double vol = rmin * rmin * (j - i + 1) * d;
      if (vol > best) {
        best = vol;
        cyl.radius = rmin;
        cyl.h_top = lo + (j + 1) * d;
        cyl.h_bottom = -(lo + i * d);
      }
    }
  }
  return cyl;
}

void checkInputs(const Eigen::Vector3d& g, int slices, int azimuths) {
  if (!g.allFinite() || g.norm() < 1e-12) throw InputError("gravity: must be a finite non-zero vector");
  if (slices < 1 || azimuths < 3) throw InputError("inscribed cylinder: slices >= 1 and azimuths >= 3 required");
}

}  // namespace

InscribedCylinder inscribedCylinder(const TriangleMesh& mesh, const Eigen::Vector3d& p_cm,
                                    const Eigen::Vector3d& gravity, int slices, int azimuths) {
  checkInputs(gravity, slices, azimuths);
  Eigen::Vector3d e1, e2;
  horizontalBasis(gravity, e1, e2);
  const Eigen::Vector3d up = -gravity.normalized();
  std::vector<Eigen::Vector3d> local(mesh.vertices.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d q = mesh.vertices[i] - p_cm;
    local[i] = {q.dot(e1), q.dot(e2), q.dot(up)};
    lo = std::min(lo, local[i].z());
    hi = std::max(hi, local[i].z());
  }
  const double dz = (hi - lo) / slices;
  const double dphi = 2.0 * std::numbers::pi / azimuths;
  // outer[k * azimuths + a]: outermost crossing of the ray at azimuth a in slice k.
  std::vector<double> outer(static_cast<std::size_t>(slices) * azimuths, 0.0);
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d* v[3] = {&local[f[0]], &local[f[1]], &local[f[2]]};
    const double zmin = std::min({v[0]->z(), v[1]->z(), v[2]->z()});
    const double zmax = std::max({v[0]->z(), v[1]->z(), v[2]->z()});
    const int k_first = std::max(0, static_cast<int>(std::ceil((zmin - lo) / dz - 0.5)));
    const int k_last = std::min(slices - 1, static_cast<int>(std::floor((zmax - lo) / dz - 0.5)));
    for (int k = k_first; k <= k_last; ++k) {
      const double z = lo + (k + 0.5) * dz;
      // Segment of the triangle in the plane at height z.
      Eigen::Vector2d pts[2];
      int np = 0;
      for (int e = 0; e < 3 && np < 2; ++e) {
        const Eigen::Vector3d& a = *v[e];
        const Eigen::Vector3d& b = *v[(e + 1) % 3];
        if ((a.z() - z) * (b.z() - z) < 0.0) {
          const double s = (z - a.z()) / (b.z() - a.z());
          const Eigen::Vector3d p = a + s * (b - a);
          pts[np++] = p.head<2>();
        }
      }
      if (np < 2) continue;
      const Eigen::Vector2d A = pts[0], B = pts[1];
      double ta = std::atan2(A.y(), A.x()), tb = std::atan2(B.y(), B.x());
      if (ta > tb) std::swap(ta, tb);
      // The segment, seen from the axis, covers the shorter arc between its end angles.
      double start = ta, span = tb - ta;
      if (span > std::numbers::pi) {
        start = tb;
        span = 2.0 * std::numbers::pi - span;
      }
      const int a0 = static_cast<int>(std::ceil(start / dphi - 0.5));
      const int a1 = static_cast<int>(std::floor((start + span) / dphi - 0.5));
      const Eigen::Vector2d AB = B - A;
      for (int ai = a0; ai <= a1; ++ai) {
        const double phi = (ai + 0.5) * dphi;
        const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
        const double den = dir.x() * AB.y() - dir.y() * AB.x();
        if (std::abs(den) < 1e-300) continue;
        const double t = (A.x() * AB.y() - A.y() * AB.x()) / den;  // ray parameter = radius
        if (!(t > 0.0)) continue;
        const int idx = ((ai % azimuths) + azimuths) % azimuths;
        double& o = outer[static_cast<std::size_t>(k) * azimuths + idx];
        o = std::max(o, t);
      }
    }
  }
  std::vector<double> R(slices);
  for (int k = 0; k < slices; ++k) {
    R[k] = *std::min_element(outer.begin() + static_cast<std::ptrdiff_t>(k) * azimuths,
                             outer.begin() + static_cast<std::ptrdiff_t>(k + 1) * azimuths);
  }
  return bestCylinder(R, lo, hi);
}

InscribedCylinder inscribedCylinder(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p_cm,
                                    const Eigen::Vector3d& gravity, int slices, int azimuths) {
  checkInputs(gravity, slices, azimuths);
  if (points.empty()) return {};
  Eigen::Vector3d e1, e2;
  horizontalBasis(gravity, e1, e2);
  const Eigen::Vector3d up = -gravity.normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : points) {
    const double z = (p - p_cm).dot(up);
    lo = std::min(lo, z);
    hi = std::max(hi, z);
  }
  if (!(hi > lo)) return {};
  const double dz = (hi - lo) / slices;
  const double dphi = 2.0 * std::numbers::pi / azimuths;
  std::vector<double> outer(static_cast<std::size_t>(slices) * azimuths, -1.0);
  for (const auto& p : points) {
    const Eigen::Vector3d q = p - p_cm;
    const double z = q.dot(up), x = q.dot(e1), y = q.dot(e2);
    const int k = std::clamp(static_cast<int>((z - lo) / dz), 0, slices - 1);
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2.0 * std::numbers::pi;
    const int a = std::clamp(static_cast<int>(phi / dphi), 0, azimuths - 1);
    double& o = outer[static_cast<std::size_t>(k) * azimuths + a];
    o = std::max(o, std::hypot(x, y));
  }
  std::vector<double> R(slices, 0.0);
  for (int k = 0; k < slices; ++k) {
    const double* row = &outer[static_cast<std::size_t>(k) * azimuths];
    int empty = 0;
    double rmin = std::numeric_limits<double>::infinity();
    for (int a = 0; a < azimuths; ++a) {
      double r = row[a];
      if (r < 0.0) {
        ++empty;
        const double l = row[(a + azimuths - 1) % azimuths], n = row[(a + 1) % azimuths];
        r = std::max(l, n);
        if (r < 0.0) continue;
      }
      rmin = std::min(rmin, r);
    }
    R[k] = (empty * 2 > azimuths || !std::isfinite(rmin)) ? 0.0 : rmin;
  }
  return bestCylinder(R, lo, hi);
}

}  // namespace graspmap::object
