// A trained unit's files (policy room, LibTorch): model.pt (weights only, written atomically) and
// net.json (the architecture), and the network they make.
#pragma once

#include <torch/torch.h>

#include <filesystem>
#include <utility>

#include "lotus/core/config.h"
#include "lotus/policy/networks.h"

namespace lotus::policy {

// Checkpoint files: weights only (model.pt) with atomic writes.
// Serialises in memory, then writes the bytes atomically (a full disk is one error naming the file).
void write_archive(torch::serialize::OutputArchive& a, const std::filesystem::path& path);
void save_weights(torch::nn::Module& module, const std::filesystem::path& path);
void load_weights(torch::nn::Module& module, const std::filesystem::path& path, torch::Device device);
void write_net_json(const NetSpec& spec, const std::filesystem::path& dir, const config::Json& extra = {});
NetSpec read_net_json(const std::filesystem::path& dir, config::Json* extra = nullptr);

// A trained unit's network (its folder's net.json and model.pt) on `device`, in eval mode; `args`
// are the constructor's arguments after the spec (the meta-controller's number of skills).
template <class Net, class... Args>
Net load_trained(const std::filesystem::path& dir, torch::Device device, Args&&... args) {
  Net net(read_net_json(dir), std::forward<Args>(args)...);
  net->to(device);
  load_weights(*net, dir / "model.pt", device);
  net->eval();
  return net;
}

// A scalar tensor of a checkpoint archive.
double read_scalar(torch::serialize::InputArchive& a, const char* key);

}  // namespace lotus::policy
