#pragma once
// The tests' reproducible draws: std::mt19937_64 is specified bit for bit by the standard, its
// distributions are not (libstdc++ and libc++ differ), so uniform variates are made here from
// the raw 64-bit draw's top 53 bits.

#include <random>

namespace stoft::test {

// Uniform on [0, 1).
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform on [lo, hi).
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

}  // namespace stoft::test
