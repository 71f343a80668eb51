#pragma once
// Randomness only through seeded generators passed in. Streams are derived from a seed
// and keys, so results do not depend on thread scheduling or on the order of work.
#include <cstdint>
#include <initializer_list>
#include <random>

namespace persona {

using Rng = std::mt19937_64;

// SplitMix64-based mixing of a seed with keys (subject, scan index, ...).
std::uint64_t deriveSeed(std::uint64_t seed, std::initializer_list<std::uint64_t> keys);

// Platform-independent draws (std:: distributions differ between standard libraries).
double uniform01(Rng& rng);
double uniform(Rng& rng, double lo, double hi);
double normal(Rng& rng, double mean = 0.0, double sd = 1.0);

}  // namespace persona
