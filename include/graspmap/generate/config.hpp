#pragma once
/// `config/generate.yaml`: defaults of `graspmap generate` (the generation options as YAML text; the
/// format lives with the options it fills, docs/ARCHITECTURE.md). Unknown keys and bad values are
/// errors naming the file, the line and the key.

#include <optional>
#include <string>

#include "graspmap/generate/generate.hpp"

namespace graspmap::generate {

struct GenerateConfig {
  GenerateOptions options;
  double sample_spacing = 0.004;
};

/// Options given on top of the configuration's (the command line of generate and pose, a batch
/// manifest's per-object options): only the fields that were given change.
struct GenerateOverrides {
  std::optional<double> sigma, mu;
  std::optional<int> orientations, threads;
  std::string fingers;  ///< "thumb,index,middle"; empty: the configuration's
  std::string search;   ///< fast | exhaustive; empty: the configuration's
  /// Sets the options that were given (the rest stays as configured); throws InputError for a bad
  /// search mode ("--search = 'x': must be fast or exhaustive").
  void applyTo(GenerateOptions& options) const;
};

/// Applies the keys present in `text` on top of `config`.
void parseGenerateConfig(const std::string& text, const std::string& source, GenerateConfig& config);

}  // namespace graspmap::generate
