// Synthetic data for the skills tests: Gaussian blobs and demonstrations made of primitives with
// known change points.
#pragma once

#include <vector>

#include "lotus/core/rng.h"
#include "lotus/skills/matrix.h"
#include "lotus/skills/skill_discovery.h"

namespace lotus::skills::test {

struct Blobs {
  RowMatrixF x;
  std::vector<int> labels;
};

// k blobs of `per` points each around random centres (|centre| ~ separation), isotropic noise.
inline Blobs make_blobs(int k, int per, int dim, double separation, double noise, Rng& rng) {
  Blobs b;
  b.x.resize(k * per, dim);
  RowMatrixD centres(k, dim);
  for (Eigen::Index i = 0; i < centres.size(); ++i) centres.data()[i] = rng.normal() * separation;
  for (int c = 0; c < k; ++c)
    for (int p = 0; p < per; ++p) {
      int i = c * per + p;
      for (int j = 0; j < dim; ++j) b.x(i, j) = float(centres(c, j) + noise * rng.normal());
      b.labels.push_back(c);
    }
  return b;
}

// One prototype vector per primitive: non-negative, fairly distinct directions (as image features).
inline RowMatrixD primitive_prototypes(int primitives, int dim, Rng& rng) {
  RowMatrixD p(primitives, dim);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = std::abs(rng.normal());
  for (int i = 0; i < primitives; ++i) p(i, i % dim) += 6.0;  // a dominant direction each
  return p;
}

// A demo that runs through `sequence` (primitive ids) with the given durations; frame features are
// the primitive's prototype plus noise; ground truth = the primitive per frame.
inline DemoFeatures make_demo(int demo, const std::vector<int>& sequence, const std::vector<int>& durations,
                              const RowMatrixD& prototypes, double noise, Rng& rng) {
  DemoFeatures d;
  d.demo = demo;
  int t = 0;
  for (int x : durations) t += x;
  const int dim = static_cast<int>(prototypes.cols());
  d.features = data::ArrayF32({t, dim});
  int f = 0;
  for (size_t s = 0; s < sequence.size(); ++s)
    for (int i = 0; i < durations[s]; ++i, ++f) {
      for (int j = 0; j < dim; ++j)
        d.features.data[size_t(f) * dim + j] = float(prototypes(sequence[s], j) + noise * rng.normal());
      d.ground_truth.push_back(sequence[s]);
    }
  return d;
}

// Durations jittered around `base` by up to +-jitter frames.
inline std::vector<int> durations(size_t n, int base, int jitter, Rng& rng) {
  std::vector<int> d;
  for (size_t i = 0; i < n; ++i) d.push_back(base + int(rng.randint(-jitter, jitter + 1)));
  return d;
}

}  // namespace lotus::skills::test
