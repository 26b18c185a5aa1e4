#pragma once

#include <cstdint>

namespace ls {

// A small, fully specified PRNG (SplitMix64 seeding + xoshiro256**), so that seeded output is
// byte-identical across compilers and standard libraries (std::*_distribution is not).
class Rng final {
public:
    explicit Rng(uint64_t seed = 0);
    uint64_t nextU64();
    // Uniform in [0, 1) with 53 random bits.
    double uniform();
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Integer uniform in [lo, hi] inclusive.
    int64_t uniformInt(int64_t lo, int64_t hi);
    // Standard normal via Box-Muller (deterministic, caches the second value).
    double normal();
    double normal(double mean, double stddev) { return mean + stddev * normal(); }
    bool bernoulli(double p) { return uniform() < p; }
    // A child stream, independent of this one's future draws: mixes `salt` into a fresh seed.
    Rng fork(uint64_t salt);

private:
    uint64_t m_s[4];
    bool m_hasSpare = false;
    double m_spare = 0.0;
};

// Mixes values into a 64-bit seed (for per-window / per-conversation streams).
uint64_t mixSeed(uint64_t a, uint64_t b);

}  // namespace ls
