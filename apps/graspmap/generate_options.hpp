#pragma once
// The generation options given on the command line (generate, pose; batch entries set the same
// fields, generate::parseBatchManifest), applied on top of the configuration file's: one
// registration here, one place that applies them (generate::GenerateOverrides::applyTo).
#include <CLI/CLI.hpp>
#include <string>

#include "graspmap/generate/config.hpp"

namespace graspmap::app {

using generate::GenerateOverrides;

/// --sigma, --orientations, --mu, --fingers, --search, and --threads when `with_threads`; every
/// description ends with `suffix` (pose: ", as given to generate").
void addGenerateOverrides(CLI::App* command, GenerateOverrides& overrides, bool with_threads,
                          const std::string& suffix = "");

}  // namespace graspmap::app
