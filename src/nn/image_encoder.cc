#include "lotus/nn/image_encoder.h"

#include "lotus/core/error.h"

namespace lotus::nn {

namespace {
torch::nn::Conv2dOptions conv(int64_t in, int64_t out, int64_t k, int64_t stride, int64_t pad) {
  return torch::nn::Conv2dOptions(in, out, k).stride(stride).padding(pad).bias(false);
}
}  // namespace

torch::Tensor spatial_softmax_keypoints(const torch::Tensor& maps) {
  const auto n = maps.size(0), k = maps.size(1), h = maps.size(2), w = maps.size(3);
  auto attn = torch::softmax(maps.reshape({n, k, h * w}), -1).reshape({n, k, h, w});
  auto opts = maps.options();
  auto ys = torch::linspace(-1, 1, h, opts);  // rows
  auto xs = torch::linspace(-1, 1, w, opts);  // columns
  auto ex = (attn.sum(2) * xs).sum(-1);       // (N, K): expectation over columns
  auto ey = (attn.sum(3) * ys).sum(-1);       // (N, K): expectation over rows
  return torch::cat({ex, ey}, 1);
}

BasicBlockImpl::BasicBlockImpl(int64_t in, int64_t out, int64_t stride) {
  conv1_ = register_module("conv1", torch::nn::Conv2d(conv(in, out, 3, stride, 1)));
  bn1_ = register_module("bn1", torch::nn::BatchNorm2d(out));
  conv2_ = register_module("conv2", torch::nn::Conv2d(conv(out, out, 3, 1, 1)));
  bn2_ = register_module("bn2", torch::nn::BatchNorm2d(out));
  if (stride != 1 || in != out) {
    down_conv_ = register_module("down_conv", torch::nn::Conv2d(conv(in, out, 1, stride, 0)));
    down_bn_ = register_module("down_bn", torch::nn::BatchNorm2d(out));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  auto h = torch::relu(bn1_->forward(conv1_->forward(x)));
  h = bn2_->forward(conv2_->forward(h));
  auto skip = down_conv_ ? down_bn_->forward(down_conv_->forward(x)) : x;
  return torch::relu(h + skip);
}

ImageEncoderImpl::ImageEncoderImpl(ImageEncoderOptions o) : options(o) {
  const auto w1 = options.width1(), w2 = options.width2();
  stem_ = register_module("stem", torch::nn::Conv2d(conv(3, w1, 7, 2, 3)));
  stem_bn_ = register_module("stem_bn", torch::nn::BatchNorm2d(w1));
  const int64_t ins[4] = {w1, w1, w1, w2}, outs[4] = {w1, w1, w2, w2}, strides[4] = {1, 1, 2, 1};
  for (int i = 0; i < 4; ++i) {
    blocks_.push_back(register_module("block" + std::to_string(i), BasicBlock(ins[i], outs[i], strides[i])));
    if (options.cond_dim() > 0)
      films_.push_back(register_module("film" + std::to_string(i), Film(FilmOptions(options.cond_dim(), outs[i]))));
  }
  keypoint_conv_ =
      register_module("keypoint_conv", torch::nn::Conv2d(torch::nn::Conv2dOptions(w2, options.keypoints(), 1)));
  proj_ = register_module("proj", torch::nn::Linear(2 * options.keypoints(), options.out_dim()));
}

torch::Tensor ImageEncoderImpl::forward(const torch::Tensor& images, const torch::Tensor& cond) {
  if (images.dim() != 4 || images.size(1) != 3)
    throw Error("ImageEncoder: expected (N, 3, H, W) images, got " + std::to_string(images.dim()) + " dims");
  auto h = torch::relu(stem_bn_->forward(stem_->forward(images)));
  h = torch::max_pool2d(h, 3, 2, 1);
  for (size_t i = 0; i < blocks_.size(); ++i) {
    h = blocks_[i]->forward(h);
    if (!films_.empty()) {
      if (!cond.defined()) throw Error("ImageEncoder: built with FiLM but called without conditioning");
      h = films_[i]->forward(h, cond);
    }
  }
  return proj_->forward(spatial_softmax_keypoints(keypoint_conv_->forward(h)));
}

}  // namespace lotus::nn
