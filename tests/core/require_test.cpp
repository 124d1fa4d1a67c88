#include "graspmap/core/require.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "graspmap/core/error.hpp"
#include "test_helpers.hpp"

using namespace graspmap;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
}  // namespace

// Each rule's message names the field, the value (shortest round trip) and the rule with its unit.
TEST(Require, MessagesNameFieldValueAndRule) {
  EXPECT_THROW_MSG(requireInRange("generate.sigma", 0.001, 0.002, 0.5, "m"), InputError,
                   "generate.sigma = 0.001: must be in [0.002, 0.5] m");
  EXPECT_THROW_MSG(requireInRange("generate.quality_fraction", 0.0, 0.0, 1.0, {}, Bounds::OpenLow), InputError,
                   "generate.quality_fraction = 0: must be in (0, 1]");
  EXPECT_THROW_MSG(requireInRange("a", 3.0, 0.0, 3.0, "rad", Bounds::OpenHigh), InputError,
                   "a = 3: must be in [0, 3) rad");
  EXPECT_THROW_MSG(requireInRange("generate.orientations", 0, 1, 100000), InputError,
                   "generate.orientations = 0: must be in [1, 100000]");
  EXPECT_THROW_MSG(requireAbove("fixture.period", -0.5, 0.0, "s"), InputError, "fixture.period = -0.5: must be > 0 s");
  EXPECT_THROW_MSG(requireAbove("r", 0.0, 0.0, "rad/s", true, "infinity disables the limit"), InputError,
                   "r = 0: must be > 0 rad/s (infinity disables the limit)");
  EXPECT_THROW_MSG(requireAtLeast("fixture.w_tot", -1e-300, 0.0), InputError, "fixture.w_tot = -1e-300: must be >= 0");
}

// The ends: closed ends belong to the interval, open ones do not; NaN breaks every rule and an
// infinite value every rule but an unbounded side.
TEST(Require, EndsNanAndInfinity) {
  EXPECT_NO_THROW(requireInRange("x", 0.002, 0.002, 0.5));
  EXPECT_NO_THROW(requireInRange("x", 0.5, 0.002, 0.5));
  EXPECT_THROW(requireInRange("x", 0.002, 0.002, 0.5, {}, Bounds::OpenLow), InputError);
  EXPECT_THROW(requireInRange("x", 0.5, 0.002, 0.5, {}, Bounds::OpenHigh), InputError);
  EXPECT_THROW(requireInRange("x", 0.3, 0.3, 0.3, {}, Bounds::Open), InputError);
  EXPECT_NO_THROW(requireInRange("x", 1, 1, 1));
  EXPECT_THROW(requireInRange("x", 2, 1, 1), InputError);
  EXPECT_THROW(requireInRange("x", kNan, -kInf, kInf), InputError);
  EXPECT_NO_THROW(requireInRange("x", kInf, 0.0, kInf));
  EXPECT_THROW(requireAbove("x", kNan, 0.0), InputError);
  EXPECT_THROW(requireAbove("x", kInf, 0.0), InputError);
  EXPECT_NO_THROW(requireAbove("x", kInf, 0.0, {}, true));
  EXPECT_NO_THROW(requireAbove("x", 1e-300, 0.0));
  EXPECT_THROW(requireAtLeast("x", kNan, 0.0), InputError);
  EXPECT_THROW(requireAtLeast("x", kInf, 0.0), InputError);
  EXPECT_NO_THROW(requireAtLeast("x", 0.0, 0.0));
}
