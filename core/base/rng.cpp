#include "core/base/rng.h"

#include <cmath>

namespace ls {

namespace {
uint64_t splitMix(uint64_t& state) {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
uint64_t rotl(uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
}
}  // namespace

Rng::Rng(uint64_t seed) {
    uint64_t state = seed;
    for (uint64_t& s : m_s)
        s = splitMix(state);
}

uint64_t Rng::nextU64() {
    const uint64_t result = rotl(m_s[1] * 5, 7) * 9;
    const uint64_t t = m_s[1] << 17;
    m_s[2] ^= m_s[0];
    m_s[3] ^= m_s[1];
    m_s[1] ^= m_s[2];
    m_s[0] ^= m_s[3];
    m_s[2] ^= t;
    m_s[3] = rotl(m_s[3], 45);
    return result;
}

double Rng::uniform() {
    return double(nextU64() >> 11) * 0x1.0p-53;
}

int64_t Rng::uniformInt(int64_t lo, int64_t hi) {
    if (hi <= lo)
        return lo;
    const uint64_t span = uint64_t(hi - lo) + 1;
    // Rejection sampling keeps the distribution exactly uniform.
    const uint64_t limit = span == 0 ? 0 : (~uint64_t(0) / span) * span;
    uint64_t x;
    do {
        x = nextU64();
    } while (limit != 0 && x >= limit);
    return lo + int64_t(span == 0 ? x : x % span);
}

double Rng::normal() {
    if (m_hasSpare) {
        m_hasSpare = false;
        return m_spare;
    }
    double u1 = uniform();
    while (u1 <= 0.0)
        u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    m_spare = r * std::sin(2.0 * M_PI * u2);
    m_hasSpare = true;
    return r * std::cos(2.0 * M_PI * u2);
}

Rng Rng::fork(uint64_t salt) {
    return Rng(mixSeed(nextU64(), salt));
}

uint64_t mixSeed(uint64_t a, uint64_t b) {
    uint64_t state = a ^ (b * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull);
    splitMix(state);
    return splitMix(state);
}

}  // namespace ls
