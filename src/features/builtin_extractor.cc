// The built-in extractor: no learned weights, so a fresh machine can run discovery. Per camera:
//   colour layout  - an 8x8 grid of mean intensity and two opponent colours (192 values);
//   gradient shape - a 4x4 grid of 8-bin signed gradient-orientation histograms of the intensity,
//                    magnitude-weighted with linear bin interpolation (128 values; a small HOG).
// Each block is scaled to unit length, so every camera and cue weighs the same. Optionally a
// proprioception block (features.proprio keys, scaled to the built-in benchmark's ranges and
// multiplied by features.proprio_weight) is appended.
#include <cmath>
#include <vector>

#include "extractors.h"
#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::features {
namespace {

constexpr int kColourGrid = 8;
constexpr int kGradGrid = 4;
constexpr int kBins = 8;
constexpr int kColourDim = kColourGrid * kColourGrid * 3;
constexpr int kGradDim = kGradGrid * kGradGrid * kBins;
constexpr int kCameraDim = kColourDim + kGradDim;
constexpr double kPi = 3.14159265358979323846;

void normalise(float* v, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += double(v[i]) * v[i];
  const double inv = s > 1e-20 ? 1.0 / std::sqrt(s) : 0.0;
  for (int i = 0; i < n; ++i) v[i] = float(v[i] * inv);
}

// Descriptor of one s x s x 3 image into out[kCameraDim].
void describe(const uint8_t* img, int s, std::vector<float>& intensity, float* out) {
  intensity.resize(size_t(s) * s);
  float* colour = out;
  float* grad = out + kColourDim;
  std::fill(out, out + kCameraDim, 0.f);
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x) {
      const uint8_t* p = img + (size_t(y) * s + x) * 3;
      const float r = p[0] / 255.f, g = p[1] / 255.f, b = p[2] / 255.f;
      intensity[size_t(y) * s + x] = (r + g + b) / 3.f;
      const int cell = (y * kColourGrid / s) * kColourGrid + x * kColourGrid / s;
      colour[cell * 3 + 0] += (r + g + b) / 3.f;
      colour[cell * 3 + 1] += r - g;
      colour[cell * 3 + 2] += 0.5f * (r + g) - b;
    }
  const float per_cell = float(s) * s / (kColourGrid * kColourGrid);
  for (int i = 0; i < kColourDim; ++i) colour[i] /= per_cell;
  normalise(colour, kColourDim);

  for (int y = 1; y + 1 < s; ++y)
    for (int x = 1; x + 1 < s; ++x) {
      const float* row = intensity.data() + size_t(y) * s;
      const float gx = row[x + 1] - row[x - 1];
      const float gy = row[x + s] - row[x - s];
      const float mag = std::sqrt(gx * gx + gy * gy);
      if (mag <= 1e-6f) continue;
      double a = std::atan2(double(gy), double(gx));  // (-pi, pi]
      double pos = (a + kPi) / (2 * kPi) * kBins - 0.5;
      int b0 = int(std::floor(pos));
      const float w1 = float(pos - b0);
      const int cell = (y * kGradGrid / s) * kGradGrid + x * kGradGrid / s;
      grad[cell * kBins + ((b0 % kBins) + kBins) % kBins] += mag * (1 - w1);
      grad[cell * kBins + ((b0 + 1) % kBins + kBins) % kBins] += mag * w1;
    }
  normalise(grad, kGradDim);
}

// Offsets and scales that bring the built-in benchmark's proprioception to about [-1, 1].
struct Scaling {
  const char* key;
  int width;
  double offset, scale;
};
constexpr Scaling kScalings[] = {
    {"gripper_states", 2, 0.0, 0.04}, {"ee_pos", 3, 0.0, 0.3},         {"ee_ori", 3, 0.0, 3.15},
    {"ee_states", 6, 0.0, 1.0},       {"joint_states", -1, 0.0, 0.05},
};
// ee_pos: the table top is near z = 0.8 and the workspace reaches about 0.5 m above it.
constexpr double kEeOffset[3] = {0.0, 0.0, 1.05};

class BuiltinExtractor : public FeatureExtractor {
 public:
  explicit BuiltinExtractor(const FeaturesConfig& cfg) : weight_(cfg.proprio_weight) {
    if (weight_ > 0) {
      keys_ = cfg.proprio;
      for (const auto& k : keys_) {
        const Scaling* sc = find(k);
        if (!sc || sc->width < 0)
          throw Error("features.proprio: key '" + k + "' has no fixed width the builtin extractor can use");
        proprio_dim_ += sc->width;
      }
    }
  }
  std::string id() const override {
    std::string id = "builtin-v1";
    if (weight_ > 0) id += strings::format("+proprio(%s)x%g", strings::join(keys_, ",").c_str(), weight_);
    return id;
  }
  int dim() const override { return 2 * kCameraDim + proprio_dim_; }
  std::vector<std::string> proprio_keys() const override { return keys_; }

  void extract(const FrameBatch& b, std::vector<float>& out) override {
    check_batch(b, true, "builtin");
    if (b.image_size < 2 * kColourGrid)
      throw Error(strings::format("builtin features: %d-pixel images are too small (at least %d)", b.image_size,
                                  2 * kColourGrid));
    if (proprio_dim_ > 0 && (!b.proprio || b.proprio_dim != proprio_dim_))
      throw Error(strings::format("builtin features: %d proprioception values per frame expected (%s), got %d",
                                  proprio_dim_, strings::join(keys_, ", ").c_str(), b.proprio ? b.proprio_dim : 0));
    const size_t frame = size_t(b.image_size) * b.image_size * 3;
    const size_t at = out.size();
    out.resize(at + size_t(b.n) * dim());
    for (int i = 0; i < b.n; ++i) {
      float* row = out.data() + at + size_t(i) * dim();
      describe(b.agentview + i * frame, b.image_size, scratch_, row);
      describe(b.eye_in_hand + i * frame, b.image_size, scratch_, row + kCameraDim);
      if (proprio_dim_ > 0) {
        const float* p = b.proprio + size_t(i) * proprio_dim_;
        float* q = row + 2 * kCameraDim;
        for (const auto& k : keys_) {
          const Scaling* sc = find(k);
          for (int j = 0; j < sc->width; ++j) {
            const double off = (k == "ee_pos" || k == "ee_states") && j < 3 ? kEeOffset[j] : sc->offset;
            *q++ = float(weight_ * (*p++ - off) / sc->scale);
          }
        }
      }
    }
  }

 private:
  static const Scaling* find(const std::string& key) {
    for (const auto& s : kScalings)
      if (key == s.key) return &s;
    return nullptr;
  }
  double weight_;
  std::vector<std::string> keys_;
  int proprio_dim_ = 0;
  std::vector<float> scratch_;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_builtin_extractor(const FeaturesConfig& cfg) {
  return std::make_unique<BuiltinExtractor>(cfg);
}

}  // namespace lotus::features
