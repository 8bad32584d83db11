#pragma once
// Shared helpers of the libFuzzer targets: the entry point's declaration, an invariant check that
// aborts (libFuzzer then saves the input as a crash), and a reader that takes control bytes off
// the front of the input.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace cellbench::fuzz {

[[noreturn]] inline void fail(const char* file, int line, const char* what) {
  std::fprintf(stderr, "%s:%d: fuzz invariant violated: %s\n", file, line, what);
  std::abort();
}

/// Equal, or both NaN (a NaN's payload and sign are not compared).
inline bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

/// Takes bytes off the front of the fuzz input; returns 0 when it runs out.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() {
    if (pos_ >= size_) return 0;
    return data_[pos_++];
  }
  /// The bytes not taken yet.
  [[nodiscard]] std::string_view rest() const {
    return {reinterpret_cast<const char*>(data_) + pos_, size_ - pos_};
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// A heap copy of exactly `s.size()` bytes: ASan reports a read one past its end, which it cannot
/// for a std::string (its capacity may be larger than its size).
class ExactCopy {
 public:
  explicit ExactCopy(std::string_view s)
      : p_(new char[s.size() + (s.empty() ? 1 : 0)]), n_(s.size()) {
    if (n_ > 0) std::memcpy(p_.get(), s.data(), n_);
  }
  [[nodiscard]] std::string_view view() const { return {p_.get(), n_}; }

 private:
  std::unique_ptr<char[]> p_;
  std::size_t n_;
};

/// Splits `s` into chunks whose sizes come from `seed` (1..64 bytes each, deterministic), the way
/// a socket read may cut a stream; `f` receives each chunk.
template <typename F>
void for_each_chunk(std::string_view s, std::uint8_t seed, F&& f) {
  std::uint32_t state = seed * 2654435761U + 1U;
  while (!s.empty()) {
    state = state * 1103515245U + 12345U;
    const std::size_t n = 1 + ((state >> 16U) % 64U);
    const std::size_t take = n < s.size() ? n : s.size();
    f(s.substr(0, take));
    s.remove_prefix(take);
  }
}

}  // namespace cellbench::fuzz

#define FUZZ_CHECK(cond)                                             \
  do {                                                               \
    if (!(cond)) ::cellbench::fuzz::fail(__FILE__, __LINE__, #cond); \
  } while (false)
