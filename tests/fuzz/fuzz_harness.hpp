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

#include "graspmap/core/error.hpp"
#include "graspmap/core/random.hpp"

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
// Mutations

/// Numbers that break parsers: 32- and 64-bit limits and their successors, signs, huge, tiny and
/// non-finite floating-point values.
inline const std::vector<std::string>& interestingNumbers() {
  static const std::vector<std::string> k{"0",
                                          "-1",
                                          "1",
                                          "3",
                                          "255",
                                          "256",
                                          "65535",
                                          "2147483647",
                                          "2147483648",
                                          "-2147483648",
                                          "4294967295",
                                          "4294967296",
                                          "9223372036854775807",
                                          "9223372036854775808",
                                          "18446744073709551615",
                                          "18446744073709551616",
                                          "99999999999999999999999",
                                          "1e308",
                                          "-1e308",
                                          "1e309",
                                          "4.9e-324",
                                          "1e-320",
                                          "nan",
                                          "-nan",
                                          "inf",
                                          "-inf",
                                          "0x7fffffff",
                                          "-0",
                                          "1.5",
                                          ""};
  return k;
}

/// Byte values that mean something to a text or binary reader.
inline const std::vector<unsigned char>& interestingBytes() {
  static const std::vector<unsigned char> k{0x00, 0xFF, '\n', '\r', '-', '+', '.', 'e', ' ', '#',  '0',
                                            '1',  '3',  '7',  '9',  '/', ':', '[', '{', '"', 0x7F, 0x80};
  return k;
}

/// Binary integers written over 4 or 8 bytes (little-endian, as x86 stores them).
inline const std::vector<std::uint64_t>& interestingWords() {
  static const std::vector<std::uint64_t> k{0,
                                            1,
                                            0x7F,
                                            0xFF,
                                            0x7FFF,
                                            0xFFFF,
                                            0x7FFFFFFF,
                                            0x80000000,
                                            0xFFFFFFFF,
                                            0x100000000,
                                            0x7FF0000000000000 /* +inf */,
                                            0xFFFFFFFFFFFFFFFF,
                                            0x8000000000000000,
                                            0xFFFFFFFFFFFFFFC0 /* 2^64 - 64 */};
  return k;
}

/// What a mutant is made with: the seed input, how it was changed (one line per mutation).
struct Mutant {
  std::string bytes;
  std::string how;
};

/// Generic byte- and line-level mutator. Every mutant is a pure function of (seed, index): a
/// single failing mutant can be regenerated without the others (GRASPMAP_FUZZ_ONLY).
class Mutator {
 public:
  /// `max_size`: mutants never grow beyond it (duplications are capped).
  explicit Mutator(std::size_t max_size = std::size_t{1} << 20) : max_size_(max_size) {}

  [[nodiscard]] Mutant mutate(const std::string& seed_input, std::uint64_t seed, std::uint64_t index) const {
    SplitMix64 rng(seed ^ (0x9E3779B97F4A7C15ull * (index + 1)));
    Mutant m{seed_input, ""};
    const int rounds = 1 + static_cast<int>(rng.next() % 3);  // 1-3 mutations stacked
    for (int r = 0; r < rounds; ++r) {
      if (!m.how.empty()) m.how += "; ";
      m.how += once(m.bytes, rng);
    }
    return m;
  }

  /// One mutation of `b` in place; returns what it did.
  std::string once(std::string& b, SplitMix64& rng) const {
    auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng.next() % n); };
    const std::size_t kind = pick(12);
    if (b.empty()) {
      b.push_back('0');
      return "insert '0' into an empty input";
    }
    switch (kind) {
      case 0: {  // truncation
        const std::size_t at = pick(b.size());
        b.resize(at);
        return "truncate at " + std::to_string(at);
      }
      case 1: {  // bit flip
        const std::size_t at = pick(b.size());
        const int bit = static_cast<int>(pick(8));
        b[at] = static_cast<char>(static_cast<unsigned char>(b[at]) ^ (1u << bit));
        return "flip bit " + std::to_string(bit) + " of byte " + std::to_string(at);
      }
      case 2: {  // interesting byte
        const std::size_t at = pick(b.size());
        const unsigned char v = interestingBytes()[pick(interestingBytes().size())];
        b[at] = static_cast<char>(v);
        return "byte " + std::to_string(at) + " = " + std::to_string(v);
      }
      case 3: {  // deletion of a range
        const std::size_t at = pick(b.size());
        const std::size_t len = 1 + pick(std::min<std::size_t>(b.size() - at, 1 + pick(256)));
        b.erase(at, len);
        return "delete " + std::to_string(len) + " bytes at " + std::to_string(at);
      }
      case 4: {  // duplication of a range
        const std::size_t at = pick(b.size());
        std::size_t len = 1 + pick(std::min<std::size_t>(b.size() - at, 1 + pick(512)));
        if (b.size() + len > max_size_) len = max_size_ > b.size() ? max_size_ - b.size() : 0;
        const std::size_t to = pick(b.size() + 1);
        const std::string piece = b.substr(at, len);
        b.insert(to, piece);
        return "duplicate " + std::to_string(len) + " bytes from " + std::to_string(at) + " to " + std::to_string(to);
      }
      case 5:  // a number in the first lines (the header)
        return replaceNumber(b, rng, headerEnd(b), "header");
      case 6:  // a number anywhere
        return replaceNumber(b, rng, b.size(), "body");
      case 7: {  // swap two lines
        std::vector<std::size_t> starts{0};
        for (std::size_t i = 0; i < b.size(); ++i)
          if (b[i] == '\n' && i + 1 < b.size()) starts.push_back(i + 1);
        if (starts.size() < 2) return "swap lines: one line only";
        const std::size_t i = pick(starts.size()), j = pick(starts.size());
        const std::size_t a = std::min(i, j), c = std::max(i, j);
        if (a == c) return "swap line " + std::to_string(a) + " with itself";
        auto lineAt = [&](std::size_t k) {
          const std::size_t s = starts[k];
          const std::size_t e = k + 1 < starts.size() ? starts[k + 1] : b.size();
          return std::pair<std::size_t, std::size_t>{s, e - s};
        };
        const auto [as, al] = lineAt(a);
        const auto [cs, cl] = lineAt(c);
        std::string la = b.substr(as, al), lc = b.substr(cs, cl);
        if (la.empty() || la.back() != '\n') la += '\n';
        if (lc.empty() || lc.back() != '\n') lc += '\n';
        b = b.substr(0, as) + lc + b.substr(as + al, cs - as - al) + la + b.substr(cs + cl);
        return "swap lines " + std::to_string(a + 1) + " and " + std::to_string(c + 1);
      }
      case 8: {  // insert a '#' comment (a line, or a '#' inside a line)
        const std::size_t at = pick(b.size() + 1);
        if (rng.next() % 2 == 0) {
          const std::size_t ls = at == 0 ? 0 : b.rfind('\n', at - 1) + 1;  // npos + 1 == 0
          b.insert(ls, "# fuzz comment\n");
          return "insert a comment line at byte " + std::to_string(ls);
        }
        b.insert(at, "#");
        return "insert '#' at " + std::to_string(at);
      }
      case 9: {  // binary integer over 4 or 8 bytes
        const std::size_t width = rng.next() % 2 == 0 ? 4 : 8;
        if (b.size() < width) return "binary word: input too short";
        const std::size_t at = pick(b.size() - width + 1);
        const std::uint64_t v = interestingWords()[pick(interestingWords().size())];
        std::memcpy(b.data() + at, &v, width);  // little-endian host
        return "write u" + std::to_string(8 * width) + " " + std::to_string(v) + " at " + std::to_string(at);
      }
      case 10: {  // random byte
        const std::size_t at = pick(b.size());
        const auto v = static_cast<unsigned char>(rng.next());
        b[at] = static_cast<char>(v);
        return "byte " + std::to_string(at) + " = " + std::to_string(v) + " (random)";
      }
      default: {  // repeat a line many times (long inputs, many records)
        std::vector<std::size_t> starts{0};
        for (std::size_t i = 0; i < b.size(); ++i)
          if (b[i] == '\n' && i + 1 < b.size()) starts.push_back(i + 1);
        const std::size_t k = pick(starts.size());
        const std::size_t s = starts[k];
        const std::size_t e = k + 1 < starts.size() ? starts[k + 1] : b.size();
        std::string line = b.substr(s, e - s);
        if (line.empty() || line.back() != '\n') line += '\n';
        std::size_t times = 2 + pick(200);
        if (b.size() + times * line.size() > max_size_) times = 1;
        std::string rep;
        for (std::size_t t = 0; t < times; ++t) rep += line;
        b.insert(e, rep);
        return "repeat line " + std::to_string(k + 1) + " " + std::to_string(times) + " times";
      }
    }
  }

 private:
  /// End of the first 12 lines (at most the first 2 KiB).
  static std::size_t headerEnd(const std::string& b) {
    std::size_t pos = 0;
    for (int l = 0; l < 12 && pos < b.size(); ++l) {
      const std::size_t e = b.find('\n', pos);
      if (e == std::string::npos) return std::min<std::size_t>(b.size(), 2048);
      pos = e + 1;
    }
    return std::min<std::size_t>(pos, 2048);
  }

  /// Replaces one decimal number (digits with an optional sign, fraction and exponent) before
  /// `end` with an interesting number.
  static std::string replaceNumber(std::string& b, SplitMix64& rng, std::size_t end, const char* where) {
    std::vector<std::pair<std::size_t, std::size_t>> nums;
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    for (std::size_t i = 0; i < end;) {
      if (digit(b[i]) || ((b[i] == '-' || b[i] == '+' || b[i] == '.') && i + 1 < end && digit(b[i + 1]))) {
        const std::size_t s = i;
        ++i;
        while (i < end && (digit(b[i]) || b[i] == '.' || b[i] == 'e' || b[i] == 'E' ||
                           ((b[i] == '-' || b[i] == '+') && (b[i - 1] == 'e' || b[i - 1] == 'E'))))
          ++i;
        nums.emplace_back(s, i - s);
      } else {
        ++i;
      }
    }
    const auto& k = interestingNumbers();
    const std::string& v = k[static_cast<std::size_t>(rng.next() % k.size())];
    if (nums.empty()) return std::string("no number in the ") + where;
    const auto [s, len] = nums[static_cast<std::size_t>(rng.next() % nums.size())];
    const std::string old = b.substr(s, len);
    b.replace(s, len, v);
    return std::string(where) + " number '" + old.substr(0, 24) + "' at " + std::to_string(s) + " -> '" + v + "'";
  }

  std::size_t max_size_;
};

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
  double seconds = 0.0;
  [[nodiscard]] bool ok() const { return !timed_out && !signaled && (exit_code == kAccepted || exit_code == kRefused); }
  [[nodiscard]] std::string describe() const {
    if (timed_out) return "timed out (killed with SIGKILL)";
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
inline CaseResult runInChild(const std::function<void()>& run, double timeout_s) {
  CaseResult r;
  int fds[2];
  if (::pipe(fds) != 0) {
    r.exit_code = -1;
    r.message = "pipe failed";
    return r;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      ::dup2(null, 1);
      ::dup2(null, 2);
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
  if (r.timed_out) return r;
  if (WIFSIGNALED(status)) {
    r.signaled = true;
    r.signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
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
