#pragma once
/// `config/generate.yaml`: defaults of `graspmap generate`. Unknown keys and bad values are
/// errors naming the file, the line and the key.

#include <string>

#include "graspmap/generate/generate.hpp"

namespace graspmap::io {

struct GenerateConfig {
  generate::GenerateOptions options;
  double sample_spacing = 0.004;
};

/// Applies the keys present in `text` on top of `config`.
void parseGenerateConfig(const std::string& text, const std::string& source, GenerateConfig& config);

}  // namespace graspmap::io
