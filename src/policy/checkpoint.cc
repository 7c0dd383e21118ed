#include "checkpoint.h"

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"

namespace lotus::policy {

namespace fs = std::filesystem;

// LibTorch writing to a full disk threw from a destructor ("terminate called after throwing
// c10::Error ... unexpected pos"); serialised in memory, a full disk is one clear error naming the
// file, and the old file stays.
void write_archive(torch::serialize::OutputArchive& a, const fs::path& path) {
  std::ostringstream bytes;
  a.save_to(bytes);
  files::write_text_atomic(path, bytes.str());
}

void save_weights(torch::nn::Module& module, const fs::path& path) {
  files::ensure_dir(path.parent_path());
  torch::serialize::OutputArchive a;
  module.save(a);
  write_archive(a, path);
}

void load_weights(torch::nn::Module& module, const fs::path& path, torch::Device device) {
  if (!fs::exists(path)) throw Error(path.string() + ": no such checkpoint");
  torch::serialize::InputArchive a;
  try {
    a.load_from(path.string(), device);
    // Module::load replaces each tensor with the stored one whatever its shape: check them, so a
    // checkpoint of another architecture is an error here, not a shape error deep in a rollout.
    auto shapes = [&module] {
      std::map<std::string, std::vector<int64_t>> m;
      for (const auto& p : module.named_parameters()) m[p.key()] = p.value().sizes().vec();
      for (const auto& b : module.named_buffers()) m[b.key()] = b.value().sizes().vec();
      return m;
    };
    const auto network = shapes();
    module.load(a);
    for (const auto& [name, stored] : shapes())
      if (stored != network.at(name))
        throw Error(
            strings::format("%s: cannot load into this network: %s has shape %s in the checkpoint, %s in the "
                            "network (net.json and model.pt disagree)",
                            path.string().c_str(), name.c_str(), c10::str(c10::IntArrayRef(stored)).c_str(),
                            c10::str(c10::IntArrayRef(network.at(name))).c_str()));
  } catch (const c10::Error& e) {
    throw Error(path.string() + ": cannot load into this network (" + std::string(e.what_without_backtrace()) + ")");
  }
}

void write_net_json(const NetSpec& spec, const fs::path& dir, const config::Json& extra) {
  config::Json j = spec.to_json();
  if (!extra.is_null()) j["extra"] = extra;
  files::write_text_atomic(dir / "net.json", j.dump(2) + "\n");
}

NetSpec read_net_json(const fs::path& dir, config::Json* extra) {
  const auto path = dir / "net.json";
  auto j = config::parse_text(files::read_text(path), path.string());
  try {
    if (extra) *extra = j.contains("extra") ? j["extra"] : config::Json();
    return NetSpec::from_json(j);
  } catch (const std::exception& e) {
    throw Error(path.string() + ": not a network description (" + e.what() + ")");
  }
}

// ---------------------------------------------------------------------------------------------

double read_scalar(torch::serialize::InputArchive& a, const char* key) {
  torch::Tensor t;
  a.read(key, t);
  return t.item<double>();
}

}  // namespace lotus::policy
