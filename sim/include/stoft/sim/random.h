#pragma once
// Reproducible random draws: std::mt19937_64 is specified bit for bit by the standard, its
// distributions are not (libstdc++ and libc++ differ), so uniform and normal variates are made
// here from raw 64-bit draws.

#include <cstdint>
#include <initializer_list>
#include <random>
#include <vector>

namespace stoft::sim {

using Rng = std::mt19937_64;

// Uniform on [0, 1) with 53 random bits.
double uniform01(Rng& rng);
double uniform(Rng& rng, double lo, double hi);
// Standard normal by Box-Muller (one variate per call; two raw draws).
double standard_normal(Rng& rng);
// Normal with the given mean and standard deviation, redrawn until within `clip` standard
// deviations of the mean (clip <= 0: no truncation).
double truncated_normal(Rng& rng, double mean, double sigma, double clip);

// SplitMix64 finalizer: a bijective mixer of 64-bit words, so distinct inputs give distinct,
// uncorrelated seeds.
std::uint64_t mix64(std::uint64_t x);
// A seed derived from a base seed and a list of indices (order matters).
std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> indices);
// The same for a list whose length is known at run time (a grid sweep's cell indices).
std::uint64_t derive_seed(std::uint64_t base, const std::vector<std::uint64_t>& indices);

}  // namespace stoft::sim
