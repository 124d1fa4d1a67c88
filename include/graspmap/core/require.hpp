#pragma once
/// Validation of options, one helper for every module (after Ceres' OPTION_GT / OPTION_OP in
/// internal/ceres/solver.cc): a value that breaks its rule throws InputError with a message that
/// names the field, the value and the rule, `generate.sigma = 0.001: must be in [0.002, 0.5] m`.
/// NaN breaks every rule; an infinite value breaks every rule but an unbounded side.

#include <concepts>
#include <string_view>

namespace graspmap {

/// Which ends of an interval belong to it.
enum class Bounds { Closed, OpenLow, OpenHigh, Open };

/// lo <= value <= hi (an end open by `bounds` excludes it): "must be in [lo, hi] unit".
void requireInRange(std::string_view field, double value, double lo, double hi, std::string_view unit = {},
                    Bounds bounds = Bounds::Closed);
/// The same for a count: "must be in [lo, hi]".
void requireIntegerInRange(std::string_view field, long long value, long long lo, long long hi);
template <std::integral T>
void requireInRange(std::string_view field, T value, long long lo, long long hi) {
  requireIntegerInRange(field, static_cast<long long>(value), lo, hi);
}
/// lo < value, finite unless `allow_infinite`: "must be > lo unit", then ` (note)` when given.
void requireAbove(std::string_view field, double value, double lo, std::string_view unit = {},
                  bool allow_infinite = false, std::string_view note = {});
/// lo <= value, finite: "must be >= lo unit".
void requireAtLeast(std::string_view field, double value, double lo, std::string_view unit = {});

}  // namespace graspmap
