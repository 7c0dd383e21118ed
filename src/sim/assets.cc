#include "lotus/sim/assets.h"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <regex>

#include "lotus/core/files.h"
#include "lotus/core/strings.h"

namespace lotus::sim {

const std::vector<std::pair<std::string, std::string>>& embedded_assets();  // generated

namespace {

namespace fs = std::filesystem;

std::string parent_of(const std::string& name) {
  auto slash = name.rfind('/');
  return slash == std::string::npos ? "" : name.substr(0, slash + 1);
}

// The inner text of <mujocoinclude> ... </mujocoinclude>.
std::string include_body(const std::string& text, const std::string& name) {
  auto open = text.find("<mujocoinclude");
  auto close = text.rfind("</mujocoinclude>");
  if (open == std::string::npos || close == std::string::npos || close < open)
    throw Error("asset " + name + ": an included file must have a <mujocoinclude> root element");
  auto start = text.find('>', open);
  return text.substr(start + 1, close - start - 1);
}

std::string expand(const std::string& text, const std::string& name, int depth) {
  if (depth > 8) throw Error("asset " + name + ": <include> nested too deeply (a cycle?)");
  static const std::regex include_re(R"re(<include\s+file\s*=\s*"([^"]+)"\s*/>)re");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), include_re);
  size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out.append(text, last, static_cast<size_t>(m.position(0)) - last);
    // relative to the including file; "../common.xml" from a scene in a subfolder
    std::string child = fs::path(parent_of(name) + m[1].str()).lexically_normal().generic_string();
    std::string child_text = asset_text(child);
    out += "<!-- begin " + m[1].str() + " -->";
    out += expand(include_body(child_text, child), child, depth + 1);
    out += "<!-- end " + m[1].str() + " -->";
    last = static_cast<size_t>(m.position(0) + m.length(0));
  }
  out.append(text, last, std::string::npos);
  return out;
}

}  // namespace

std::vector<std::string> asset_names() {
  std::vector<std::string> names;
  for (const auto& [n, _] : embedded_assets()) names.push_back(n);
  return names;
}

std::string asset_text(const std::string& name) {
  if (const char* dir = std::getenv("LOTUS_ASSETS"); dir && *dir) {
    fs::path p = fs::path(dir) / name;
    if (!fs::exists(p)) throw Error("asset " + name + " not found in LOTUS_ASSETS=" + dir + " (" + p.string() + ")");
    return files::read_text(p);
  }
  for (const auto& [n, text] : embedded_assets())
    if (n == name) return text;
  std::string hint = strings::closest(name, asset_names());
  throw Error("asset " + name + " is not embedded in this binary" +
              (hint.empty() ? std::string() : " (did you mean " + hint + "?)"));
}

std::string expanded_scene_xml(const std::string& name) { return expand(asset_text(name), name, 0); }

ModelPtr compile_xml(const std::string& xml, const std::string& label) {
  install_mujoco_handlers();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw MujocoError("MuJoCo: cannot allocate a virtual file for " + label);
  int idx = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw MujocoError("scene " + label + ": MuJoCo cannot compile it: " + error);
  return ModelPtr(m);
}

ModelPtr load_scene(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, ModelPtr> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, compile_xml(expanded_scene_xml(name), name)).first;
  return copy_model(it->second.get());
}

}  // namespace lotus::sim
