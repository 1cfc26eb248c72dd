// SPDX-License-Identifier: MIT
// Counter-based random numbers for the bootstrap (Salmon et al. 2011, "Parallel random numbers:
// as easy as 1, 2, 3", Random123 Philox4x64-10). Replicate r of stream s draws from the counter
// (r, i, s, 0) under the key (seed, stream tag), so every replicate's numbers are fixed by the
// seed alone, whatever thread computes it or in what order. Non-uniform variates come from
// boost::math quantiles (inversion), never from std:: distributions, whose output differs
// between standard libraries.
#pragma once

#include <Random123/philox.h>

#include <cstdint>
#include <string_view>

namespace admix::fit {

// SplitMix64 finaliser: spreads a few structured bits (group ids, speeds) over the whole word.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// FNV-1a 64 over bytes; used for stream tags and data hashes.
inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 0xCBF29CE484222325ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001B3ull;
  }
  return h;
}

class CounterStream {
 public:
  CounterStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t replicate)
      : key_{{seed, stream}}, ctr_{{replicate, 0, stream, 0}} {}

  // Uniform on the open interval (0, 1): 53 random bits, offset by half a unit.
  double uniform() {
    if (used_ == 4) {
      block_ = rng_(ctr_, key_);
      ctr_.v[1] += 1;
      used_ = 0;
    }
    const std::uint64_t bits = block_.v[used_++] >> 11;
    return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
  }

  // Integer uniform in [0, n) by multiply-shift of 53 bits (bias below 2^-40 for n < 2^13).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>(uniform() * static_cast<double>(n)) % n;
  }

 private:
  using Rng = r123::Philox4x64;
  Rng rng_;
  Rng::key_type key_;
  Rng::ctr_type ctr_;
  Rng::ctr_type block_{};
  int used_ = 4;
};

}  // namespace admix::fit
