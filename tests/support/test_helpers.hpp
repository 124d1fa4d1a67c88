#pragma once
// Shared test helpers: Eigen comparisons with tolerance (eigen_testing.hpp), "throws with this message", temporary
// directories and running the graspmap binary.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vector>

#include "eigen_testing.hpp"

/// Expects `stmt` to throw `type` whose what() contains `substring`. The value of `stmt` is discarded
/// on purpose: -Wunused-result ([[nodiscard]]) is off for it alone.
#define EXPECT_THROW_MSG(stmt, type, substring)                                                  \
  do {                                                                                           \
    bool thrown_ = false;                                                                        \
    try {                                                                                        \
      _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wunused-result\"") stmt; \
      _Pragma("GCC diagnostic pop")                                                              \
    } catch (const type& e_) {                                                                   \
      thrown_ = true;                                                                            \
      EXPECT_NE(std::string(e_.what()).find(substring), std::string::npos)                       \
          << "message: " << e_.what() << "\n  expected to contain: " << (substring);             \
    } catch (const std::exception& e_) {                                                         \
      ADD_FAILURE() << "threw another exception: " << e_.what();                                 \
      thrown_ = true;                                                                            \
    }                                                                                            \
    if (!thrown_) ADD_FAILURE() << "expected " #type " from: " #stmt;                            \
  } while (0)

namespace graspmap::test {

/// A fresh directory under the test temp dir, removed at destruction.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("graspmap-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }
  [[nodiscard]] std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(file(name), std::ios::binary) << bytes;
    return file(name);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs the graspmap tool with `args` (shell-quoted by the caller), capturing stdout and stderr.
/// Runs `command` through the shell, capturing stdout, stderr and the exit code.
inline RunResult runCommand(const std::string& command) {
  TempDir tmp;
  const std::string out = tmp.file("stdout"), err = tmp.file("stderr");
  const std::string cmd = command + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

/// The graspmap tool with `args`.
inline RunResult runTool(const std::string& args) { return runCommand(std::string(GRASPMAP_BIN) + " " + args); }

inline std::string sourceDir() { return GRASPMAP_SOURCE_DIR; }

/// `needle` occurs in `hay` (a command's output, a file's text).
inline bool has(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

/// The number after the first `"key": ` in a JSON text (NaN when absent).
inline double jsonNumber(const std::string& json, const std::string& key) {
  const auto pos = json.find("\"" + key + "\": ");
  if (pos == std::string::npos) return std::nan("");
  return std::stod(json.substr(pos + key.size() + 4));
}

/// Starts graspmap with `args` (no shell: a shell's background job would ignore SIGINT), stdout
/// and stderr to the given files; returns its PID.
inline pid_t spawnTool(std::vector<std::string> words, const std::string& out, const std::string& err) {
  words.insert(words.begin(), GRASPMAP_BIN);
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The PID of a process that has exited and been reaped: no process has it (barring reuse).
inline pid_t deadPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

}  // namespace graspmap::test
