#pragma once
/// Numbers in messages: the shortest text that reads back as the same double ("1e-09", "0.3",
/// "1e+30", "nan"), never std::to_string's fixed six decimals ("0.000000") or 300 digits.

#include <string>

namespace graspmap {

[[nodiscard]] std::string numberText(double v);

}  // namespace graspmap
