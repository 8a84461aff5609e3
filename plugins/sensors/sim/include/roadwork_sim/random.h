// Deterministic random numbers for the simulator. Counter-based seeding (seed, stream, index)
// lets every frame and scan draw its own numbers independently of what was simulated before, so
// skipping work (no rendering, a later start) never changes the other outputs.
#pragma once

#include <cmath>
#include <cstdint>

namespace roadwork::sim {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline std::uint64_t hash_combine(std::uint64_t a, std::uint64_t b) { return splitmix64(a ^ splitmix64(b)); }

// Well-known stream ids so that two consumers of one seed never share numbers.
enum class Stream : std::uint64_t {
  kWorld = 1,      // generators: jitter, scenery, colours
  kCamera = 2,     // per-frame brightness and noise offsets
  kLidar = 3,      // contour noise per scan
  kGnss = 4,       // fix noise
  kDataset = 5,    // dataset variation and sampling
  kAppearance = 6, // per-object appearance (colour variation)
  kPointCloud = 7, // spinning LiDAR range noise per scan
  kRandomise = 8,  // dataset domain randomisation (camera per drive, device materials per object)
};

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(splitmix64(seed)) {}
  Rng(std::uint64_t seed, Stream stream, std::uint64_t index = 0)
      : state_(hash_combine(hash_combine(seed, static_cast<std::uint64_t>(stream)), index)) {}

  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // [0, 1)
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // [0, n)
  int below(int n) { return n <= 0 ? 0 : static_cast<int>(uniform() * n); }
  bool chance(double p) { return uniform() < p; }
  // Standard normal (Box-Muller; one value per call keeps the sequence simple to reason about).
  double normal() {
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }

 private:
  std::uint64_t state_;
};

}  // namespace roadwork::sim
