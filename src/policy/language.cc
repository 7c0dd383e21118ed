#include "lotus/policy/language.h"

#include <cctype>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/hash.h"
#include "lotus/core/strings.h"

namespace lotus::policy {

namespace {

void add_feature(std::vector<float>& v, const std::string& feature, float weight) {
  const uint64_t h = fnv1a64(feature);
  const size_t bucket = static_cast<size_t>(h % v.size());
  v[bucket] += (h >> 63) ? -weight : weight;
}

class BuiltinEmbedding : public LanguageEmbedding {
 public:
  explicit BuiltinEmbedding(int dim) : dim_(dim) {}
  int dim() const override { return dim_; }
  std::vector<float> embed(const std::string& instruction) const override {
    return builtin_sentence_embedding(instruction, dim_);
  }
  std::string id() const override { return "builtin-hash-ngram-v1/" + std::to_string(dim_); }

 private:
  int dim_;
};

class FileEmbedding : public LanguageEmbedding {
 public:
  explicit FileEmbedding(std::filesystem::path path) : path_(std::move(path)), table_(load_embedding_file(path_)) {
    dim_ = static_cast<int>(table_.begin()->second.size());
  }
  int dim() const override { return dim_; }
  std::vector<float> embed(const std::string& instruction) const override {
    auto it = table_.find(instruction);
    if (it != table_.end()) return it->second;
    std::vector<std::string> keys;
    for (const auto& kv : table_) keys.push_back(kv.first);
    std::string msg = path_.string() + ": no embedding for the instruction '" + instruction + "'";
    std::string near = strings::closest(instruction, keys);
    if (!near.empty()) msg += " (closest: '" + near + "')";
    throw Error(msg);
  }
  std::string id() const override { return "file/" + path_.filename().string() + "/" + std::to_string(dim_); }

 private:
  std::filesystem::path path_;
  std::map<std::string, std::vector<float>> table_;
  int dim_ = 0;
};

}  // namespace

std::vector<float> builtin_sentence_embedding(const std::string& instruction, int dim) {
  std::vector<std::string> words;
  std::string cur;
  for (unsigned char c : instruction) {
    if (std::isalnum(c)) {
      cur += static_cast<char>(std::tolower(c));
    } else if (!cur.empty()) {
      words.push_back(cur);
      cur.clear();
    }
  }
  if (!cur.empty()) words.push_back(cur);
  if (words.empty()) throw Error("language embedding: the instruction '" + instruction + "' has no words");
  std::vector<float> v(static_cast<size_t>(dim), 0.0f);
  for (size_t i = 0; i < words.size(); ++i) {
    add_feature(v, "w:" + words[i], 1.0f);
    if (i + 1 < words.size()) add_feature(v, "b:" + words[i] + " " + words[i + 1], 1.0f);
    const std::string padded = "#" + words[i] + "#";
    for (size_t j = 0; j + 3 <= padded.size(); ++j) add_feature(v, "c:" + padded.substr(j, 3), 0.5f);
  }
  double norm = 0;
  for (float x : v) norm += double(x) * x;
  norm = std::sqrt(norm);
  if (norm > 0)
    for (float& x : v) x = static_cast<float>(x / norm);
  return v;
}

std::map<std::string, std::vector<float>> load_embedding_file(const std::filesystem::path& path) {
  const auto j = config::parse_text(files::read_text(path), path.string());
  if (!j.is_object() || j.empty())
    throw Error(path.string() + ": expected a JSON object {\"instruction\": [floats], ...}");
  std::map<std::string, std::vector<float>> out;
  size_t dim = 0;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!it.value().is_array() || it.value().empty())
      throw Error(path.string() + ": the embedding of '" + it.key() + "' is not a non-empty list of numbers");
    std::vector<float> v;
    for (const auto& x : it.value()) {
      if (!x.is_number()) throw Error(path.string() + ": the embedding of '" + it.key() + "' holds a non-number");
      v.push_back(x.get<float>());
    }
    if (dim == 0) dim = v.size();
    if (v.size() != dim)
      throw Error(strings::format("%s: the embedding of '%s' has %zu values, the others %zu", path.string().c_str(),
                                  it.key().c_str(), v.size(), dim));
    out[it.key()] = std::move(v);
  }
  return out;
}

std::unique_ptr<LanguageEmbedding> make_language_embedding(const LanguageConfig& cfg) {
  if (cfg.source == "builtin") return std::make_unique<BuiltinEmbedding>(cfg.dim);
  if (cfg.file.empty()) throw ConfigError("config: policy.language.source = file needs policy.language.file");
  return std::make_unique<FileEmbedding>(cfg.file);
}

}  // namespace lotus::policy
