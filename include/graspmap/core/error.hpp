#pragma once
/// Error types of graspmap. Exceptions are for broken preconditions and unusable input
/// (files, fields, values); per-sample outcomes (an IK that does not converge, a pose without a
/// force-closure grasp) are statuses in results, never exceptions.

#include <stdexcept>
#include <string>

namespace graspmap {

/// Unusable input. what() is one line that names the file or field, the value and the rule,
/// e.g. "hand.yaml: fingers[1].joints[2].limits: lower 1.2 > upper 0.5".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A feature that is requested but not available in this build or this version.
class NotImplementedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace graspmap
