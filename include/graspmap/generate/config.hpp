#pragma once
/// `config/generate.yaml`: defaults of `graspmap generate` (the generation options as YAML text; the
/// format lives with the options it fills, docs/ARCHITECTURE.md). Unknown keys and bad values are
/// errors naming the file, the line and the key.

#include <string>

#include "graspmap/generate/generate.hpp"

namespace graspmap::generate {

struct GenerateConfig {
  GenerateOptions options;
  double sample_spacing = 0.004;
};

/// Applies the keys present in `text` on top of `config`.
void parseGenerateConfig(const std::string& text, const std::string& source, GenerateConfig& config);

}  // namespace graspmap::generate
