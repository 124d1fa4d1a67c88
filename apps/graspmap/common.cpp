// Shared helpers of both executables (common.hpp).
#include "common.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/version.hpp"

namespace graspmap::app {

GlobalOptions& globals() {
  static GlobalOptions g;
  return g;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) out.push_back(part);
  return out;
}

CLI::Option* addJsonFlag(CLI::App* command, bool& flag, const std::string& description) {
  return command->add_flag("--json", flag, description);
}

CLI::Option* addHandOption(CLI::App* command, std::string& hand, std::string& extra, const std::string& description) {
  command->add_option("--hand-extra", extra,
                      "A URDF hand's extra YAML (palm and fingertip links, fingertip radius, TCP); default: beside "
                      "the URDF, its stem + .hand.yaml");
  return command->add_option("--hand", hand, description);
}

std::optional<std::string> handExtra(const std::string& extra) {
  return extra.empty() ? std::nullopt : std::optional<std::string>(extra);
}

CLI::Option* addScale(CLI::App* command, double& scale, const std::string& description) {
  return command->add_option("--scale", scale, description);
}

CLI::Validator inRange(const std::string& name, long long lo, long long hi) {
  const std::string rule = "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [name, lo, hi, rule](std::string& text) -> std::string {
        // The integer CLI11 will read (strtoll with base 0, the whole text); other text is refused
        // by CLI11's conversion.
        errno = 0;
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 0);
        if (text.empty() || end != text.c_str() + text.size()) return {};
        // Beyond long long: CLI11 would clamp it and report another number.
        if (errno == ERANGE || v < lo || v > hi) throw InputError(name + " = " + text + ": " + rule);
        return {};
      },
      "INT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

CLI::Validator oneOf(const std::string& name, const std::vector<std::string>& choices) {
  std::string rule = "must be ";
  for (std::size_t i = 0; i < choices.size(); ++i) {
    rule += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  }
  std::string description;
  for (const auto& c : choices) description += (description.empty() ? "" : ",") + c;
  return CLI::Validator(
      [name, choices, rule](std::string& text) -> std::string {
        for (const auto& c : choices)
          if (text == c) return {};
        throw InputError(name + " = '" + text + "': " + rule);
      },
      "{" + description + "}");
}

json::Value toJson(const Eigen::Vector3d& v) { return json::Array{v.x(), v.y(), v.z()}; }

void warn(const std::string& message) {
  if (globals().quiet) return;
  std::fflush(stdout);
  std::fprintf(stderr, "warning: %s\n", terminalText(message).c_str());
}

void printJson(const json::Value& v) { std::cout << v.dump(2) << '\n'; }

const map::GraspMap& loadMapUntilExit(const std::string& path) {
  static auto* kept = new std::vector<const map::GraspMap*>;  // never destroyed, reachable
  kept->push_back(new map::GraspMap(map::loadMap(path)));
  return *kept->back();
}

const map::MappedMap& mappedMapUntilExit(const std::string& path) {
  static auto* kept = new std::vector<const map::MappedMap*>;  // never destroyed, reachable
  kept->push_back(new map::MappedMap(path));
  return *kept->back();
}

map::PhysicsResults loadPhysicsForMap(const std::string& path, const std::string& map_path, const map::GraspMap& map) {
  return loadPhysicsForMap(path, map_path, map.poses.size());
}

map::PhysicsResults loadPhysicsForMap(const std::string& path, const std::string& map_path, std::size_t map_poses) {
  map::PhysicsResults r = map::loadPhysicsResults(path);
  map::checkResultsMatchMap(r, path, map::xxh3Hex(readFile(map_path)), map_poses, map_path);
  return r;
}

std::size_t physicsMuIndex(const map::PhysicsResults& r, const std::optional<double>& mu, const std::string& path) {
  if (!mu) return 0;
  const int m = r.muIndex(*mu);
  if (m < 0) {
    std::string have;
    for (const double v : r.mu) {
      if (!have.empty()) have += ',';
      have += numberText(v);
    }
    throw InputError("--physics-mu = " + numberText(*mu) + ": " + path + " holds results for mu " + have + " only");
  }
  return static_cast<std::size_t>(m);
}

namespace {

/// "graspmap object info": the command path of `a` (the deepest parsed one: its help answers a
/// usage error).
std::string commandPath(const CLI::App* a) {
  std::string path;
  for (; a != nullptr && a->get_parent() != nullptr; a = a->get_parent()) path = " " + a->get_name() + path;
  return "graspmap" + path;
}

const CLI::App* deepestParsed(const CLI::App& app) {
  const CLI::App* a = &app;
  for (bool deeper = true; deeper;) {
    deeper = false;
    for (const CLI::App* sub : a->get_subcommands()) {
      a = sub;
      deeper = true;
      break;
    }
  }
  return a;
}

/// Refuses a word where a command is expected that names none: "'infoo' is not a graspmap
/// command (did you mean 'info'?)". Only the words before the first option of a subcommand are
/// commands (an option's value may look like anything).
void checkCommandWords(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (!word.empty() && word[0] == '-') {
      if (at == &app) continue;  // the global flags take no value
      return;
    }
    std::vector<std::string> names;
    for (CLI::App* sub : at->get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
    const bool has_positionals = !at->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty();
    if (names.empty() || has_positionals) return;
    if (std::find(names.begin(), names.end(), word) != names.end()) {
      at = at->get_subcommand(word);
      continue;
    }
    const std::string path = commandPath(at);
    const std::string guess = closestName(word, names);
    throw InputError("'" + word + "' is not a " + path + " command" +
                     (guess.empty() ? " (see " + path + " --help)" : " (did you mean '" + guess + "'?)"));
  }
}

/// CLI11's usage error as one line: its message, lower-cased where it starts a sentence, and the
/// help to read. An unknown option is named rather than the required option it hid ("info --bogus"
/// made CLI11 report "file is required": the subcommand passes what it does not know to its parent).
std::string usageError(const CLI::App& app, const CLI::ParseError& e) {
  std::string message = e.what();
  for (const std::string& extra : app.remaining(true)) {
    if (extra.size() > 1 && extra[0] == '-') {
      message = "unknown option " + extra;
      break;
    }
  }
  if (message.size() > 1 && std::isupper(static_cast<unsigned char>(message[0])) &&
      (std::islower(static_cast<unsigned char>(message[1])) || message[1] == ' '))
    message[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(message[0])));
  for (char& c : message)
    if (c == '\n' || c == '\r') c = ' ';
  while (!message.empty() && message.back() == ' ') message.pop_back();
  return message + " (see " + commandPath(deepestParsed(app)) + " --help)";
}

std::string appTitle() {
  return "graspmap " GRASPMAP_VERSION_STRING
         ": graspability maps and dynamic virtual fixtures for semi-autonomous grasping";
}

}  // namespace

CLI::App makeApp() {
  return CLI::App(appTitle());
}

int runCommandLine(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners, int argc, char** argv) {
  app.require_subcommand(1);
  app.set_version_flag("--version", GRASPMAP_VERSION_STRING);
  app.add_flag("-q,--quiet", globals().quiet, "No progress, no warnings and no notes on stderr (stdout unchanged)");
  // Global flags (--quiet) are accepted after the subcommand too.
  std::function<void(CLI::App*)> fall = [&](CLI::App* a) {
    for (CLI::App* sub : a->get_subcommands([](CLI::App*) { return true; })) {
      sub->fallthrough();
      fall(sub);
    }
  };
  fall(&app);
  try {
    checkCommandWords(app, argc, argv);
    try {
      app.parse(argc, argv);  // the inRange/oneOf checks throw InputError from here
    } catch (const CLI::ParseError& e) {
      if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: on stdout
      std::fprintf(stderr, "error: %s\n", terminalText(usageError(app, e)).c_str());
      return kExitError;
    }
    // The command's inputs are noted as it reads them; no output may be one of them.
    const InputTracking inputs;
    for (auto& [cmd, run] : runners) {
      if (cmd->parsed()) return run();
    }
    std::fprintf(stderr, "error: no command given (see graspmap --help)\n");
    return kExitError;
  } catch (const graspmap::InputError& e) {
    std::fprintf(stderr, "error: %s\n", terminalText(e.what()).c_str());
    return kExitError;
  } catch (const graspmap::NotImplementedError& e) {
    std::fprintf(stderr, "error: not implemented: %s\n", terminalText(e.what()).c_str());
    return kExitError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", terminalText(e.what()).c_str());
    return kExitError;
  }
}

int runTopLevel(int argc, char** argv) {
  CLI::App app = makeApp();
  for (const CommandInfo& c : commands()) app.add_subcommand(c.name, c.description);
  std::vector<std::pair<CLI::App*, Runner>> none;
  return runCommandLine(app, none, argc, argv);
}

}  // namespace graspmap::app
