#pragma once
// The generation options given on the command line (generate, pose; batch entries set the same
// fields), applied on top of the configuration file's: one registration, one place that applies them.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "graspmap/generate/generate.hpp"

namespace graspmap::app {

struct GenerateOverrides {
  std::optional<double> sigma, mu;
  std::optional<int> orientations, threads;
  std::string fingers;  ///< "thumb,index,middle"; empty: the configuration's
  std::string search;   ///< fast | exhaustive; empty: the configuration's
  /// Sets the options that were given (the rest stays as configured); throws InputError for a bad --search.
  void applyTo(generate::GenerateOptions& options) const;
};

/// --sigma, --orientations, --mu, --fingers, --search, and --threads when `with_threads`; every
/// description ends with `suffix` (pose: ", as given to generate").
void addGenerateOverrides(CLI::App* command, GenerateOverrides& overrides, bool with_threads,
                          const std::string& suffix = "");

}  // namespace graspmap::app
