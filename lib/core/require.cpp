#include "graspmap/core/require.hpp"

#include <cmath>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap {

namespace {

[[noreturn]] void refuse(std::string_view field, const std::string& value, const std::string& rule,
                         std::string_view unit, std::string_view note = {}) {
  std::string m = std::string(field) + " = " + value + ": must be " + rule;
  if (!unit.empty()) m += " " + std::string(unit);
  if (!note.empty()) m += " (" + std::string(note) + ")";
  throw InputError(m);
}

}  // namespace

void requireInRange(std::string_view field, double value, double lo, double hi, std::string_view unit, Bounds bounds) {
  const bool open_lo = bounds == Bounds::OpenLow || bounds == Bounds::Open;
  const bool open_hi = bounds == Bounds::OpenHigh || bounds == Bounds::Open;
  const bool ok = (open_lo ? value > lo : value >= lo) && (open_hi ? value < hi : value <= hi);
  if (ok) return;
  refuse(field, numberText(value),
         std::string("in ") + (open_lo ? "(" : "[") + numberText(lo) + ", " + numberText(hi) + (open_hi ? ")" : "]"),
         unit);
}

void requireIntegerInRange(std::string_view field, long long value, long long lo, long long hi) {
  if (value >= lo && value <= hi) return;
  refuse(field, std::to_string(value), "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", {});
}

void requireAbove(std::string_view field, double value, double lo, std::string_view unit, bool allow_infinite,
                  std::string_view note) {
  if (value > lo && (allow_infinite || std::isfinite(value))) return;
  refuse(field, numberText(value), "> " + numberText(lo), unit, note);
}

void requireAtLeast(std::string_view field, double value, double lo, std::string_view unit) {
  if (value >= lo && std::isfinite(value)) return;
  refuse(field, numberText(value), ">= " + numberText(lo), unit);
}

}  // namespace graspmap
