// Deterministic random numbers. Every draw in GTOS derives from an explicit seed (run seed,
// stage, task, car...), and generators are plain copyable values so that a simulator snapshot
// carries its generators with it. The algorithms are fixed here (not std::*_distribution, whose
// output differs between standard libraries), so a seed means the same numbers everywhere.
#pragma once

#include <array>
#include <cstdint>

namespace gtos {

// SplitMix64 step: a good 64-bit mixer, used to expand seeds.
inline std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// SplitMix64's output function of one 64-bit counter: a stateless hash, the i-th output of a
// counter-based generator (used where draws must be independent and vectorizable).
inline std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Combines a seed with a stream id (car index, task id, ...) into an independent seed.
inline std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t s = seed ^ (0xD1B54A32D192ED03ULL * (stream + 1));
  SplitMix64(&s);
  return SplitMix64(&s);
}

// xoshiro256** (Blackman & Vigna): 256-bit state, trivially copyable.
class Rng {
 public:
  Rng() : Rng(0) {}
  explicit Rng(std::uint64_t seed) {
    std::uint64_t s = seed;
    for (auto& w : s_) w = SplitMix64(&s);
  }

  std::uint64_t NextU64() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  std::uint32_t NextU32() { return static_cast<std::uint32_t>(NextU64() >> 32); }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's nearly-divisionless method, unbiased).
  std::uint64_t UniformInt(std::uint64_t n);

  // Standard normal, exact (Marsaglia polar method).
  double Normal();
  // Standard normal from a 4096-piece linear inverse-CDF table: one 32-bit draw, no libm call,
  // cheap enough for 1080 LiDAR beams a scan. Tails are cut at |z| = 4.89 (p = 2^-20); the
  // variance is within 0.5 % of 1 (tested).
  float FastNormal() { return NormalFromBits(NextU32()); }
  // The same table applied to 32 given random bits (for counter-based, vectorizable draws).
  static float NormalFromBits(std::uint32_t u) {
    const std::uint32_t i = u >> 20;
    const float frac = static_cast<float>(u & 0xFFFFFu) * 0x1.0p-20f;
    const float* t = NormalTable();
    return t[i] + frac * (t[i + 1] - t[i]);
  }
  static const float* NormalTable();  // 4097 entries

  bool operator==(const Rng& other) const = default;

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  std::array<std::uint64_t, 4> s_{};
};

}  // namespace gtos
