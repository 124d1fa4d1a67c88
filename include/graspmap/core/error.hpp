#pragma once
/// Error types of graspmap. Exceptions are for broken preconditions and unusable input
/// (files, fields, values); per-sample outcomes (an IK that does not converge, a pose without a
/// force-closure grasp) are statuses in results, never exceptions.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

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

/// A run asked to stop (a signal) before it finished. what() says how far it got and where that
/// progress was saved; `done` of `total` work items are complete, `checkpoint` holds them ("" when
/// nothing was saved).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(const std::string& message, std::size_t done_items, std::size_t total_items, std::string checkpoint_path)
      : std::runtime_error(message), done(done_items), total(total_items), checkpoint(std::move(checkpoint_path)) {}
  std::size_t done, total;
  std::string checkpoint;
};

}  // namespace graspmap
