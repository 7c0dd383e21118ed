// The baseline: each camera area-averaged to raw_size x raw_size RGB in [0, 1], both concatenated.
#include <vector>

#include "extractors.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::features {
namespace {

// Mean of each (cell x cell) block of an s x s x 3 image into out[r * r * 3].
void area_average(const uint8_t* img, int s, int r, float* out) {
  for (int cy = 0; cy < r; ++cy) {
    const int y0 = cy * s / r, y1 = std::max(y0 + 1, (cy + 1) * s / r);
    for (int cx = 0; cx < r; ++cx) {
      const int x0 = cx * s / r, x1 = std::max(x0 + 1, (cx + 1) * s / r);
      double acc[3] = {0, 0, 0};
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
          for (int c = 0; c < 3; ++c) acc[c] += img[(size_t(y) * s + x) * 3 + c];
      const double n = double(y1 - y0) * (x1 - x0) * 255.0;
      for (int c = 0; c < 3; ++c) out[(cy * r + cx) * 3 + c] = float(acc[c] / n);
    }
  }
}

class RawPixelsExtractor : public FeatureExtractor {
 public:
  explicit RawPixelsExtractor(int size) : r_(size) {}
  std::string id() const override { return strings::format("raw_pixels-%d", r_); }
  int dim() const override { return 2 * r_ * r_ * 3; }
  void extract(const FrameBatch& b, std::vector<float>& out) override {
    check_batch(b, true, "raw_pixels");
    if (b.image_size < r_)
      throw Error(strings::format("raw_pixels features: %d-pixel images are smaller than features.raw_size = %d",
                                  b.image_size, r_));
    const size_t frame = size_t(b.image_size) * b.image_size * 3, half = size_t(r_) * r_ * 3;
    size_t at = out.size();
    out.resize(at + size_t(b.n) * dim());
    for (int i = 0; i < b.n; ++i) {
      area_average(b.agentview + i * frame, b.image_size, r_, out.data() + at + size_t(i) * dim());
      area_average(b.eye_in_hand + i * frame, b.image_size, r_, out.data() + at + size_t(i) * dim() + half);
    }
  }

 private:
  int r_;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_raw_pixels_extractor(const FeaturesConfig& cfg) {
  return std::make_unique<RawPixelsExtractor>(cfg.raw_size);
}

}  // namespace lotus::features
