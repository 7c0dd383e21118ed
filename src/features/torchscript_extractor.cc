// A user-exported TorchScript model as the frame encoder (DINOv2 ViT-B/14 in the paper, exported by
// scripts/export_dinov2.py; CLIP or R3M work the same way). Per camera: flip the stored OpenGL frame
// upright, scale to [0, 1], resize (bilinear) to input_size^2, ImageNet normalisation, forward, and
// pool: a (N, tokens, C) output is averaged over its tokens (a real global mean; `top_left` keeps
// token 0, the reference's accident), a (N, C, h, w) map over h and w, a (N, C) output is used as
// it is. The two cameras' vectors are concatenated. This is the only file that includes LibTorch.
#include <torch/script.h>

#include <fstream>

#include "extractors.h"
#include "lotus/core/error.h"
#include "lotus/core/hash.h"
#include "lotus/core/strings.h"

namespace lotus::features {
namespace {

std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint64_t h = kFnv1aOffset;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h = fnv1a64_bytes(buf, static_cast<size_t>(in.gcount()), h);
  }
  return hex64(h);
}

class TorchScriptExtractor : public FeatureExtractor {
 public:
  explicit TorchScriptExtractor(const FeaturesConfig& cfg) : cfg_(cfg) {
    if (cfg.model.empty())
      throw Error(
          "features.extractor = torchscript needs features.model = the exported model file "
          "(see scripts/export_dinov2.py)");
    if (!std::ifstream(cfg.model).good()) throw Error("features.model: cannot open '" + cfg.model + "'");
    try {
      module_ = torch::jit::load(cfg.model, torch::kCPU);
    } catch (const c10::Error& e) {
      throw Error("features.model: '" + cfg.model + "' is not a TorchScript model: " + e.what_without_backtrace());
    }
    module_.eval();
    hash_ = file_hash(cfg.model);
    // One forward on a blank frame tells the output width.
    torch::NoGradGuard ng;
    per_camera_ = static_cast<int>(forward(torch::zeros({1, 3, cfg.input_size, cfg.input_size})).size(1));
  }

  std::string id() const override {
    return strings::format("torchscript-%s-%d-%s%s", hash_.c_str(), cfg_.input_size, cfg_.pooling.c_str(),
                           cfg_.flip_upright ? "" : "-noflip");
  }
  int dim() const override { return 2 * per_camera_; }

  void extract(const FrameBatch& b, std::vector<float>& out) override {
    check_batch(b, true, "torchscript");
    torch::NoGradGuard ng;
    torch::Tensor a = encode(b.agentview, b.n, b.image_size);
    torch::Tensor e = encode(b.eye_in_hand, b.n, b.image_size);
    torch::Tensor f = torch::cat({a, e}, 1).to(torch::kFloat32).contiguous();
    const float* p = f.data_ptr<float>();
    out.insert(out.end(), p, p + f.numel());
  }

 private:
  // (n, 3, s, s) preprocessed input from stored uint8 frames.
  torch::Tensor preprocess(const uint8_t* images, int n, int s) const {
    torch::Tensor x = torch::from_blob(const_cast<uint8_t*>(images), {n, s, s, 3}, torch::kUInt8)
                          .permute({0, 3, 1, 2})
                          .to(torch::kFloat32)
                          .div(255.0);
    if (cfg_.flip_upright) x = x.flip({2});  // OpenGL rows run bottom-up
    if (s != cfg_.input_size) x = at::upsample_bilinear2d(x, {cfg_.input_size, cfg_.input_size}, false);
    const torch::Tensor mean = torch::tensor({0.485f, 0.456f, 0.406f}).view({1, 3, 1, 1});
    const torch::Tensor std = torch::tensor({0.229f, 0.224f, 0.225f}).view({1, 3, 1, 1});
    return (x - mean) / std;
  }

  torch::Tensor encode(const uint8_t* images, int n, int s) {
    std::vector<torch::Tensor> parts;
    const size_t frame = size_t(s) * s * 3;
    for (int i = 0; i < n; i += cfg_.batch_size) {
      const int m = std::min(cfg_.batch_size, n - i);
      parts.push_back(forward(preprocess(images + size_t(i) * frame, m, s)));
    }
    return torch::cat(parts, 0);
  }

  // Forward + pooling to (n, C).
  torch::Tensor forward(const torch::Tensor& x) {
    torch::jit::IValue v;
    try {
      v = module_.forward({x});
    } catch (const c10::Error& e) {
      throw Error(
          "features.model '" + cfg_.model + "' failed on a " +
          strings::format("%lldx3x%lldx%lld", (long long)x.size(0), (long long)x.size(2), (long long)x.size(3)) +
          " input (was it exported at features.input_size?): " + e.what_without_backtrace());
    }
    if (v.isTuple()) v = v.toTuple()->elements().at(0);
    if (!v.isTensor()) throw Error("features.model '" + cfg_.model + "' does not return a tensor");
    torch::Tensor t = v.toTensor().to(torch::kFloat32);
    const bool top_left = cfg_.pooling == "top_left";
    switch (t.dim()) {
      case 2:
        return t;
      case 3:
        return top_left ? t.select(1, 0) : t.mean(1);  // (N, tokens, C)
      case 4:
        return top_left ? t.select(3, 0).select(2, 0) : t.mean({2, 3});  // (N, C, h, w)
      default:
        throw Error(
            strings::format("features.model '%s' returns a %lld-d tensor; expected (N, C), (N, tokens, C) "
                            "or (N, C, h, w)",
                            cfg_.model.c_str(), (long long)t.dim()));
    }
  }

  FeaturesConfig cfg_;
  torch::jit::script::Module module_;
  std::string hash_;
  int per_camera_ = 0;
};

}  // namespace

std::unique_ptr<FeatureExtractor> make_torchscript_extractor(const FeaturesConfig& cfg) {
  return std::make_unique<TorchScriptExtractor>(cfg);
}

}  // namespace lotus::features
