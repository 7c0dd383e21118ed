// Explicit randomness: no global generator. Every function that samples takes an Rng (or a seed).
// Same seed, same result, on every platform (the distributions are ours, not the standard
// library's implementation-defined ones).
#pragma once

#include <cstdint>
#include <random>
#include <string_view>
#include <utility>
#include <vector>

namespace lotus {

// A deterministic 64-bit seed for a named sub-stream of `seed` ("datagen/task3", "train/skill2").
uint64_t derive_seed(uint64_t seed, std::string_view tag);
uint64_t derive_seed(uint64_t seed, uint64_t index);

class Rng {
 public:
  explicit Rng(uint64_t seed = 1) : engine_(seed), seed_(seed) {}

  uint64_t seed() const { return seed_; }
  uint64_t next_u64() { return engine_(); }
  // Uniform in [0, 1).
  double uniform() { return (engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [lo, hi).
  int64_t randint(int64_t lo, int64_t hi);
  // Standard normal (Box-Muller, cached pair).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  bool bernoulli(double p) { return uniform() < p; }

  template <class T>
  void shuffle(std::vector<T>& v) {
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[static_cast<size_t>(randint(0, int64_t(i)))]);
  }
  // A generator for an independent named sub-stream.
  Rng fork(std::string_view tag) const { return Rng(derive_seed(seed_, tag)); }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  uint64_t seed_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace lotus
