#include "graspmap/core/number_list.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap {

std::vector<double> parseNumberList(const std::string& text, const std::string& field, std::size_t count,
                                    const std::string& expected) {
  std::vector<double> v;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string part = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    // strtod, not stod: stod refuses a subnormal such as 1e-320 (ERANGE on underflow) as if it were
    // not a number. ERANGE with an infinite result is an overflow.
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(part.c_str(), &end);
    if (end == part.c_str() ||
        part.find_first_not_of(" \t", static_cast<std::size_t>(end - part.c_str())) != std::string::npos)
      throw InputError(field + " = '" + text + "': '" + part + "' is not a number");
    if (errno == ERANGE && std::isinf(d))
      throw InputError(field + " = '" + text + "': '" + part + "' is not a number (beyond the range of a double)");
    v.push_back(d);
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  if (v.size() != count) throw InputError(field + " = '" + text + "': " + expected);
  for (double d : v)
    if (!std::isfinite(d)) throw InputError(field + " = '" + text + "': values must be finite");
  return v;
}

Eigen::Vector3d parseVec3(const std::string& text, const std::string& field) {
  const std::vector<double> v = parseNumberList(text, field, 3, "expected three comma-separated numbers x,y,z");
  return {v[0], v[1], v[2]};
}

Eigen::Quaterniond parseUnitQuaternion(const std::string& text, const std::string& field, double tolerance) {
  const std::vector<double> v = parseNumberList(text, field, 4, "expected four numbers qw,qx,qy,qz");
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!(std::abs(q.norm() - 1.0) <= tolerance)) {
    throw InputError(field + " = '" + text + "': not a unit quaternion (norm " + numberText(q.norm()) + ")");
  }
  return q.normalized();
}

Eigen::Isometry3d parsePose(const std::string& text, const std::string& field) {
  const std::vector<double> v = parseNumberList(text, field, 7, "expected x,y,z,qw,qx,qy,qz");
  Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (q.norm() < 1e-9) throw InputError(field + " = '" + text + "': the quaternion is zero");
  q.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

}  // namespace graspmap
