#pragma once
// The deterministic mutation fuzzer of docs/robustness.md: mutants of valid seed inputs made with
// SplitMix64 from fixed seeds, each run in a fork()ed child with a timeout. A case passes when the
// child accepts the input or refuses it with graspmap::InputError and a non-empty message; a
// signal, a hang, another exception type or an empty message fails the test, naming the target,
// the seed, the mutant index and the mutations, with the input saved under the build directory.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <typeinfo>
#include <vector>

#include "fuzz_mutator.hpp"
#include "graspmap/core/error.hpp"

#ifndef GRASPMAP_FUZZ_OUT_DIR
#define GRASPMAP_FUZZ_OUT_DIR "fuzz-failures"
#endif

// AddressSanitizer reserves terabytes of shadow address space: no RLIMIT_AS under it.
#if defined(__SANITIZE_ADDRESS__)
#define GRASPMAP_FUZZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GRASPMAP_FUZZ_ASAN 1
#endif
#endif
#ifndef GRASPMAP_FUZZ_ASAN
#define GRASPMAP_FUZZ_ASAN 0
#endif

namespace graspmap::fuzz {

// ---------------------------------------------------------------------------------------------
// Running one case in a child process

/// Exit codes of the child: 0 accepted, 2 refused with InputError and a message, 3 another
/// exception type, 4 an InputError with an empty message.
enum ChildExit { kAccepted = 0, kRefused = 2, kOtherException = 3, kEmptyMessage = 4 };

/// Runs `parse(input)` the way the child does, in this process: the exit code and the message.
inline int classify(const std::function<void()>& run, std::string& message) {
  try {
    run();
    return kAccepted;
  } catch (const graspmap::InputError& e) {
    message = e.what();
    return message.empty() ? kEmptyMessage : kRefused;
  } catch (const std::exception& e) {
    message = std::string("not an InputError: ") + typeid(e).name() + ": " + e.what();
    return kOtherException;
  } catch (...) {
    message = "not an InputError: an exception of unknown type";
    return kOtherException;
  }
}

struct CaseResult {
  bool timed_out = false;
  bool signaled = false;
  int signal = 0;
  int exit_code = -1;
  std::string message;  ///< the child's what() (first 1 KiB)
  std::string report;   ///< under a sanitizer: its report from the child's stderr (first 4 KiB)
  double seconds = 0.0;
  [[nodiscard]] bool ok() const { return !timed_out && !signaled && (exit_code == kAccepted || exit_code == kRefused); }
  [[nodiscard]] std::string describe() const {
    const std::string d = timed_out ? std::string("timed out (killed with SIGKILL)") : what();
    return report.empty() ? d : d + "\n  sanitizer report of the child:\n" + report;
  }
  [[nodiscard]] std::string what() const {
    if (signaled) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    switch (exit_code) {
      case kAccepted:
        return "accepted";
      case kRefused:
        return "refused: " + message;
      case kOtherException:
        return "threw " + message;
      case kEmptyMessage:
        return "InputError with an empty message";
      default:
        return "child exited with " + std::to_string(exit_code);
    }
  }
};

/// Address space of a child: the parsers' inputs here are at most a few MiB, so an allocation
/// that hits this is one the file does not justify (std::bad_alloc fails the case).
constexpr rlim_t kChildAddressSpace = rlim_t{2} << 30;

/// The sanitizer report in a child's stderr: from the first line that starts one (ASan, LSan,
/// UBSan's `runtime error:`) on, at most 4 KiB; empty when there is none.
inline std::string sanitizerReport(const std::string& err) {
  std::size_t at = std::string::npos;
  for (const char* marker : {"ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:"})
    at = std::min(at, err.find(marker));
  if (at == std::string::npos) return {};
  at = err.rfind('\n', at);
  at = at == std::string::npos ? 0 : at + 1;
  return err.substr(at, 4096);
}

/// Waits for child `pid` to exit until `timeout_s` after `t0`: true when it did (not yet reaped,
/// unless no pidfd was available), false after killing it with SIGKILL (reaped). Sleeps in poll()
/// on a pidfd (Linux >= 5.3) so that a 1 ms case costs 1 ms, else polls waitpid with backoff.
inline bool waitWithTimeout(pid_t pid, double timeout_s, std::chrono::steady_clock::time_point t0) {
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
#ifdef SYS_pidfd_open
  const int pfd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
  if (pfd >= 0) {
    bool exited = false;
    while (!exited) {
      const double left = timeout_s - elapsed();
      if (left <= 0) break;
      pollfd p{pfd, POLLIN, 0};
      const int rc = ::poll(&p, 1, static_cast<int>(left * 1000) + 1);
      exited = rc > 0;
    }
    ::close(pfd);
    if (!exited) {
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
    }
    return exited;
  }
#endif
  auto sleep_us = std::chrono::microseconds(20);
  while (true) {
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid)
      return true;
    if (elapsed() > timeout_s) {
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      return false;
    }
    std::this_thread::sleep_for(sleep_us);
    sleep_us = std::min(sleep_us * 2, std::chrono::microseconds(2000));
  }
}

/// Runs `run` in a fork()ed child with `timeout_s`; the child's what() comes back through a pipe.
/// The child's stdout and stderr go to /dev/null (PCL and assimp may print), and its address
/// space is capped (kChildAddressSpace) (not under AddressSanitizer, whose shadow memory needs more).
/// Under AddressSanitizer the child's stderr goes to a temporary file instead, and a failed case
/// carries the sanitizer report found there (CaseResult::report), so that a CI log shows it.
inline CaseResult runInChild(const std::function<void()>& run, double timeout_s) {
  CaseResult r;
  int fds[2];
  if (::pipe(fds) != 0) {
    r.exit_code = -1;
    r.message = "pipe failed";
    return r;
  }
  std::FILE* err_log = GRASPMAP_FUZZ_ASAN ? std::tmpfile() : nullptr;
  std::fflush(stdout);
  std::fflush(stderr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(err_log != nullptr ? ::fileno(err_log) : null, 2);
    }
#if !GRASPMAP_FUZZ_ASAN
    rlimit lim{kChildAddressSpace, kChildAddressSpace};
    ::setrlimit(RLIMIT_AS, &lim);
#endif
    std::string message;
    const int code = classify(run, message);
    if (message.size() > 1024) message.resize(1024);
    std::size_t off = 0;
    while (off < message.size()) {
      const ssize_t w = ::write(fds[1], message.data() + off, message.size() - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::_exit(code);
  }
  ::close(fds[1]);
  if (pid < 0) {
    ::close(fds[0]);
    if (err_log != nullptr) std::fclose(err_log);
    r.message = "fork failed";
    return r;
  }
  r.timed_out = !waitWithTimeout(pid, timeout_s, t0);
  int status = 0;
  if (!r.timed_out) ::waitpid(pid, &status, 0);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char buf[1100];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) r.message.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  if (!r.timed_out && WIFSIGNALED(status)) {
    r.signaled = true;
    r.signal = WTERMSIG(status);
  } else if (!r.timed_out && WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  }
  if (err_log != nullptr) {
    if (!r.ok()) {
      std::string err;
      std::rewind(err_log);
      while ((n = static_cast<ssize_t>(std::fread(buf, 1, sizeof buf, err_log))) > 0)
        err.append(buf, static_cast<std::size_t>(n));
      r.report = sanitizerReport(err);
    }
    std::fclose(err_log);
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// A campaign: one target, its seed inputs, a number of mutants

/// How many cases and which seed: the defaults of the test, overridable from the environment
/// (GRASPMAP_FUZZ_CASES=N multiplies nothing, it sets the count; GRASPMAP_FUZZ_SEED=S;
/// GRASPMAP_FUZZ_ONLY=I runs mutant I alone, in this process, so that a debugger sees it).
struct Campaign {
  std::string target;                             ///< names the test and the failure files
  std::vector<std::string> seeds;                 ///< valid inputs the mutants start from
  std::function<void(const std::string&)> parse;  ///< runs the target on one input
  /// Optional structure-aware mutator (the map's rehashing modes); the generic one otherwise.
  std::function<Mutant(const std::string& seed_input, std::uint64_t seed, std::uint64_t index)> mutate;
  std::size_t cases = 400;  ///< the tests set their own
  std::uint64_t seed = 1;
  double timeout_s = 5.0;
  std::size_t max_size = std::size_t{1} << 20;
};

struct CampaignStats {
  std::size_t cases = 0, accepted = 0, refused = 0, failed = 0;
  double seconds = 0.0, slowest = 0.0;
};

inline std::uint64_t envNumber(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  return std::strtoull(v, nullptr, 10);
}

/// Saves a failing input under the build directory; returns its path.
inline std::string saveFailure(const std::string& target, std::uint64_t seed, std::uint64_t index,
                               const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(GRASPMAP_FUZZ_OUT_DIR, ec);
  const std::string path = std::string(GRASPMAP_FUZZ_OUT_DIR) + "/" + target + "-seed" + std::to_string(seed) +
                           "-mutant" + std::to_string(index) + ".bin";
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// Runs the campaign: mutant i starts from seed input i mod seeds.size(). Fails the current test
/// for every bad case (the first 10 in detail and saved, or GRASPMAP_FUZZ_MAX_REPORTS).
inline CampaignStats runCampaign(const Campaign& c) {
  CampaignStats st;
  const std::uint64_t seed = envNumber("GRASPMAP_FUZZ_SEED", c.seed);
  const std::uint64_t cases = envNumber("GRASPMAP_FUZZ_CASES", c.cases);
  const char* only_env = std::getenv("GRASPMAP_FUZZ_ONLY");
  const bool only = only_env != nullptr && *only_env != '\0';
  const std::uint64_t only_index = only ? std::strtoull(only_env, nullptr, 10) : 0;
  const std::uint64_t max_reports = envNumber("GRASPMAP_FUZZ_MAX_REPORTS", 10);
  const Mutator generic(c.max_size);
  const auto t0 = std::chrono::steady_clock::now();
  // The seeds themselves come first: each must be accepted (otherwise the mutants test little).
  if (!only) {
    for (std::size_t s = 0; s < c.seeds.size(); ++s) {
      std::string message;
      const int code = classify([&] { c.parse(c.seeds[s]); }, message);
      EXPECT_EQ(code, kAccepted) << c.target << ": seed input " << s << " is not accepted: " << message;
    }
  }
  for (std::uint64_t i = only ? only_index : 0; i < (only ? only_index + 1 : cases); ++i) {
    const std::string& base = c.seeds[static_cast<std::size_t>(i % c.seeds.size())];
    const Mutant m = c.mutate ? c.mutate(base, seed, i) : generic.mutate(base, seed, i);
    CaseResult r;
    if (only) {  // in this process: a crash is seen by the debugger, not hidden in a child
      std::printf("%s seed %llu mutant %llu: %s (%zu bytes)\n", c.target.c_str(), static_cast<unsigned long long>(seed),
                  static_cast<unsigned long long>(i), m.how.c_str(), m.bytes.size());
      r.exit_code = classify([&] { c.parse(m.bytes); }, r.message);
      std::printf("  -> %s\n", r.describe().c_str());
    } else {
      r = runInChild([&] { c.parse(m.bytes); }, c.timeout_s);
    }
    ++st.cases;
    st.slowest = std::max(st.slowest, r.seconds);
    if (r.ok()) {
      (r.exit_code == kAccepted ? st.accepted : st.refused) += 1;
      continue;
    }
    ++st.failed;
    if (st.failed <= max_reports) {
      const std::string path = saveFailure(c.target, seed, i, m.bytes);
      ADD_FAILURE() << c.target << " seed " << seed << " mutant " << i << " (" << m.how << "): " << r.describe()
                    << "\n  input saved to " << path << "\n  reproduce in-process: GRASPMAP_FUZZ_SEED=" << seed
                    << " GRASPMAP_FUZZ_ONLY=" << i << " fuzz_test --gtest_filter='*" << c.target << "*'";
    }
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[fuzz] %-22s seed %llu: %zu cases, %zu accepted, %zu refused, %zu failed; %.2f s (slowest %.3f s)\n",
              c.target.c_str(), static_cast<unsigned long long>(seed), st.cases, st.accepted, st.refused, st.failed,
              st.seconds, st.slowest);
  EXPECT_EQ(st.failed, 0u) << c.target << ": " << st.failed << " of " << st.cases << " cases failed";
  return st;
}

}  // namespace graspmap::fuzz
