#pragma once
// The mutations of the fuzzer (docs/robustness.md): byte- and line-level edits of a valid input,
// drawn from SplitMix64 so that mutant i of a seed is a pure function of (seed, i). No gtest here:
// the libFuzzer seed tool uses the same seeds.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/random.hpp"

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

}  // namespace graspmap::fuzz
