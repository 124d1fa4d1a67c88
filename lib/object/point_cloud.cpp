// PCL is included here only (slow headers).
#include "graspmap/object/point_cloud.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <numbers>
#include <queue>
#include <string>

#include "graspmap/core/error.hpp"

namespace graspmap::object {

void validateCloud(const PointCloud& cloud, const std::string& source) {
  if (cloud.points.empty()) throw InputError(source + ": empty point cloud");
  if (cloud.hasNormals() && cloud.normals.size() != cloud.points.size()) {
    throw InputError(source + ": " + std::to_string(cloud.normals.size()) + " normals for " +
                     std::to_string(cloud.points.size()) + " points");
  }
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!cloud.points[i].allFinite()) {
      throw InputError(source + ": point " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
    }
    if (cloud.hasNormals()) {
      if (!cloud.normals[i].allFinite()) {
        throw InputError(source + ": normal " + std::to_string(i) + " is not finite (NaN or Inf)");
      }
      if (cloud.normals[i].norm() < 1e-12) throw InputError(source + ": normal " + std::to_string(i) + " is zero");
    }
  }
  if (cloud.points.size() < 4) throw InputError(source + ": point cloud has fewer than 4 points");
}

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3d>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const auto& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return cloud;
}

struct Knn {
  std::vector<std::vector<int>> idx;
  std::vector<std::vector<float>> sqr;
};

Knn knnGraph(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int k) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  Knn g;
  g.idx.resize(cloud->size());
  g.sqr.resize(cloud->size());
  const int kk = std::min<int>(k + 1, static_cast<int>(cloud->size()));
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    tree.nearestKSearch((*cloud)[i], kk, g.idx[i], g.sqr[i]);
  }
  return g;
}

}  // namespace

std::vector<Eigen::Vector3d> estimateOutwardNormals(const std::vector<Eigen::Vector3d>& points,
                                                    const NormalEstimationOptions& opt) {
  if (opt.k_neighbours < 3) {
    throw InputError("normals.k_neighbours = " + std::to_string(opt.k_neighbours) + ": must be >= 3");
  }
  const auto cloud = toPcl(points);
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;  // single-threaded: deterministic
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setInputCloud(cloud);
  ne.setSearchMethod(tree);
  ne.setKSearch(opt.k_neighbours);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);

  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());

  const std::size_t n = points.size();
  std::vector<Eigen::Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& nn = normals[i];
    Eigen::Vector3d v(nn.normal_x, nn.normal_y, nn.normal_z);
    if (!v.allFinite() || v.norm() < 1e-9) {
      v = points[i] - centroid;  // degenerate neighbourhood: fall back to the radial direction
      if (v.norm() < 1e-12) v = Eigen::Vector3d::UnitZ();
    }
    out[i] = v.normalized();
  }

  // Orientation propagation over the k-NN graph (Prim's MST, weights 1 - |n_i . n_j|).
  const Knn g = knnGraph(cloud, opt.k_neighbours);
  std::vector<char> done(n, 0);
  using Item = std::pair<double, std::pair<std::size_t, std::size_t>>;  // (weight, (from, to))
  std::size_t remaining = n;
  while (remaining > 0) {
    // Root: the farthest unvisited point from the centroid; its normal faces away from it.
    std::size_t root = n;
    double far = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) continue;
      const double d = (points[i] - centroid).squaredNorm();
      if (d > far) {
        far = d;
        root = i;
      }
    }
    if (out[root].dot(points[root] - centroid) < 0.0) out[root] = -out[root];
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    heap.push({0.0, {root, root}});
    while (!heap.empty()) {
      const auto [w, e] = heap.top();
      heap.pop();
      const std::size_t to = e.second;
      if (done[to]) continue;
      if (to != e.first && out[e.first].dot(out[to]) < 0.0) out[to] = -out[to];
      done[to] = 1;
      --remaining;
      for (const int nb : g.idx[to]) {
        const auto j = static_cast<std::size_t>(nb);
        if (done[j]) continue;
        heap.push({1.0 - std::abs(out[to].dot(out[j])), {to, j}});
      }
    }
  }
  return out;
}

SurfaceSamples cloudSamples(const PointCloud& cloud, const NormalEstimationOptions& opt) {
  SurfaceSamples s;
  s.points = cloud.points;
  if (cloud.hasNormals()) {
    s.normals.reserve(cloud.normals.size());
    for (const auto& nrm : cloud.normals) s.normals.push_back(nrm.normalized());
  } else {
    s.normals = estimateOutwardNormals(cloud.points, opt);
  }
  const auto pc = toPcl(cloud.points);
  const Knn g = knnGraph(pc, opt.k_neighbours);
  s.areas.resize(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const double rk2 = g.sqr[i].empty() ? 0.0 : static_cast<double>(g.sqr[i].back());
    const double k = std::max<double>(1.0, static_cast<double>(g.idx[i].size()) - 1.0);
    s.areas[i] = std::numbers::pi * rk2 / k;
  }
  return s;
}

}  // namespace graspmap::object
