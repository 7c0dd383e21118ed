#include "lotus/policy/language.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

double dot(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += double(a[i]) * b[i];
  return s;
}

TEST(BuiltinLanguage, DeterministicNormalisedAndDiscriminative) {
  auto a = builtin_sentence_embedding("open the top drawer of the cabinet", 128);
  auto a2 = builtin_sentence_embedding("Open the top drawer, of the cabinet!", 128);
  auto b = builtin_sentence_embedding("put the bowl on the plate", 128);
  auto c = builtin_sentence_embedding("open the middle drawer of the cabinet", 128);
  ASSERT_EQ(a.size(), 128u);
  EXPECT_EQ(a, a2);  // case and punctuation do not matter
  EXPECT_NEAR(dot(a, a), 1.0, 1e-5);
  EXPECT_LT(dot(a, b), 0.5);
  EXPECT_GT(dot(a, c), dot(a, b));  // shared words -> more similar
  EXPECT_LT(dot(a, c), 0.999);
  EXPECT_THROW(builtin_sentence_embedding("  ,, ", 16), Error);
  LanguageConfig cfg;
  cfg.dim = 128;
  auto e = make_language_embedding(cfg);
  EXPECT_EQ(e->embed("put the bowl on the plate"), b);
  EXPECT_EQ(e->dim(), 128);
}

TEST(FileLanguage, LoadsVectorsAndNamesAMissingInstruction) {
  test::TempDir dir;
  files::write_text_atomic(dir / "emb.json", R"({"open the drawer": [1, 0, 0.5], "turn on the stove": [0, 1, 2]})");
  LanguageConfig cfg;
  cfg.source = "file";
  cfg.file = (dir / "emb.json").string();
  auto e = make_language_embedding(cfg);
  EXPECT_EQ(e->dim(), 3);
  EXPECT_EQ(e->embed("turn on the stove"), (std::vector<float>{0, 1, 2}));
  try {
    e->embed("open the drawers");
    FAIL() << "expected an error";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("emb.json"), std::string::npos) << m;
    EXPECT_NE(m.find("'open the drawers'"), std::string::npos) << m;
    EXPECT_NE(m.find("closest: 'open the drawer'"), std::string::npos) << m;
  }
  files::write_text_atomic(dir / "bad.json", R"({"a": [1, 2], "b": [1]})");
  EXPECT_THROW(load_embedding_file(dir / "bad.json"), Error);
  cfg.file = "";
  EXPECT_THROW(make_language_embedding(cfg), Error);
}

}  // namespace
}  // namespace lotus::policy
