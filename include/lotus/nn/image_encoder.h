// The image encoder of LIBERO's ResNet-T: a ResNet-18 trunk (stem + layer1 + layer2, trained from
// scratch, BatchNorm) with optional FiLM after each of its 4 BasicBlocks, then spatial-softmax
// keypoints -> Linear -> one token. "slim" widths (16, 32) are the CPU variant.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "lotus/nn/mlp.h"

namespace lotus::nn {

struct ImageEncoderOptions {
  explicit ImageEncoderOptions(int64_t out_dim = 64) : out_dim_(out_dim) {}
  TORCH_ARG(int64_t, out_dim);
  TORCH_ARG(int64_t, width1) = 64;     // stem and layer1 channels (slim: 16)
  TORCH_ARG(int64_t, width2) = 128;    // layer2 channels (slim: 32)
  TORCH_ARG(int64_t, keypoints) = 32;  // spatial-softmax keypoint maps
  TORCH_ARG(int64_t, cond_dim) = 0;    // FiLM conditioning width; 0 = no FiLM
};

// Spatial softmax over each keypoint map; returns the expected (x, y) on a [-1, 1] grid: (N, 2K).
torch::Tensor spatial_softmax_keypoints(const torch::Tensor& maps);

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int64_t in, int64_t out, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, down_conv_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr}, bn2_{nullptr}, down_bn_{nullptr};
};
TORCH_MODULE(BasicBlock);

// (N, 3, H, W) float in [0, 1] (+ optional (N, cond_dim) conditioning) -> (N, out_dim).
class ImageEncoderImpl : public torch::nn::Module {
 public:
  explicit ImageEncoderImpl(ImageEncoderOptions options);
  torch::Tensor forward(const torch::Tensor& images, const torch::Tensor& cond = {});
  ImageEncoderOptions options;

 private:
  torch::nn::Conv2d stem_{nullptr}, keypoint_conv_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  std::vector<BasicBlock> blocks_;
  std::vector<Film> films_;
  torch::nn::Linear proj_{nullptr};
};
TORCH_MODULE(ImageEncoder);

}  // namespace lotus::nn
