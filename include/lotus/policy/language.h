// Task-instruction embeddings for the meta-controller and the flat policy (LibTorch-free).
//   builtin: a deterministic sentence embedding that needs no download. The lower-cased instruction
//            is split into words; word unigrams (weight 1), word bigrams (weight 1) and the
//            character trigrams of each "#word#" (weight 0.5) are hashed with 64-bit FNV-1a into
//            `dim` buckets with a hash-derived sign (feature hashing), summed, and L2-normalised.
//            Different instructions get different, mostly near-orthogonal vectors; instructions that
//            share words share components. It carries no semantics beyond shared words.
//   file:    precomputed vectors (e.g. BERT pooler outputs a user exported) from a JSON object
//            {"instruction": [floats], ...}; every vector has the same width.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lotus/policy/policy_config.h"

namespace lotus::policy {

class LanguageEmbedding {
 public:
  virtual ~LanguageEmbedding() = default;
  virtual int dim() const = 0;
  // The embedding of one instruction; a lotus::Error for an empty or (file) unknown instruction.
  virtual std::vector<float> embed(const std::string& instruction) const = 0;
  // Identifies source and settings (stored with checkpoints, so a policy is never run with another).
  virtual std::string id() const = 0;
};

// The builtin hashed n-gram embedding.
std::vector<float> builtin_sentence_embedding(const std::string& instruction, int dim);

// Builds the embedding chosen by cfg.source.
std::unique_ptr<LanguageEmbedding> make_language_embedding(const LanguageConfig& cfg);

// Loads a JSON embedding file; a lotus::Error names the file for bad JSON or mixed widths.
std::map<std::string, std::vector<float>> load_embedding_file(const std::filesystem::path& path);

}  // namespace lotus::policy
