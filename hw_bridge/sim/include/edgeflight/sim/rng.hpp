#pragma once
// Deterministic random numbers that give the same sequence on every platform for a seed:
// PCG32 (O'Neill, XSH-RR) for integers, and Box-Muller for Gaussians, because the standard
// library's distributions are implementation-defined.

#include <cmath>
#include <cstdint>

namespace edgeflight::sim {

class Pcg32 {
 public:
  // `stream` selects one of 2^63 independent sequences for the same seed.
  explicit Pcg32(std::uint64_t seed = 0x853c49e6748fea9bULL, std::uint64_t stream = 0xda3e39cb94b95bdbULL) {
    seed_stream(seed, stream);
  }
  void seed_stream(std::uint64_t seed, std::uint64_t stream) {
    state_ = 0u;
    inc_ = (stream << 1u) | 1u;
    next_u32();
    state_ += seed;
    next_u32();
  }
  std::uint32_t next_u32() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() {
    const std::uint64_t hi = next_u32() >> 5u;  // 27 bits
    const std::uint64_t lo = next_u32() >> 6u;  // 26 bits
    return static_cast<double>((hi << 26u) | lo) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_ = 1;
};

// Standard normal samples by the Box-Muller transform (pairs; the second one is cached).
class GaussianRng {
 public:
  explicit GaussianRng(std::uint64_t seed = 1, std::uint64_t stream = 0) : rng_(seed, stream) {}
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - rng_.uniform();  // (0, 1]: log stays finite
    const double u2 = rng_.uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }
  Pcg32& uniform_source() { return rng_; }

 private:
  Pcg32 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace edgeflight::sim
