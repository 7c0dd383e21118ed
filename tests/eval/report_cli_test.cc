// The real binary: `lotus report`, `lotus compare --out` (compare.html), and the report opened
// in headless Chromium (a screenshot that is not blank).
#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>
#include <set>

#include "eval/report_fixture.h"
#include "lotus/core/files.h"
#include "lotus/sim/image_io.h"
#include "lotus/skills/skill_library.h"
#include "support/test_support.h"

namespace lotus::eval {
namespace {

namespace fs = std::filesystem;

size_t count(const std::string& s, const std::string& needle) {
  size_t n = 0;
  for (size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + needle.size())) ++n;
  return n;
}

TEST(ReportCommand, WritesReportHtml) {
  test::TempDir d;
  test_fixture::write_run(d / "run");
  auto r = test::run_lotus({"report", (d / "run").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + (d / "run/report.html").string()), std::string::npos) << r.out;
  std::string page = files::read_text(d / "run/report.html");
  EXPECT_EQ(count(page, "src=\"data:image/gif;base64,"), 10u);
  // Report settings by --set, strictly checked.
  auto one = test::run_lotus(
      {"report", (d / "run").string(), "--set", "report.episodes_per_task=1", "--out", (d / "o").string()});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(count(files::read_text(d / "o/report.html"), "src=\"data:image/gif;base64,"), 5u);
  auto typo = test::run_lotus({"report", (d / "run").string(), "--set", "report.episodes_per_tsk=1"});
  EXPECT_EQ(typo.exit_code, 1);
  EXPECT_NE(typo.err.find("report.episodes_per_tsk"), std::string::npos) << typo.err;
  // The run's own config.json report section is the default.
  config::Json cfg = config::Json::parse(files::read_text(d / "run/config.json"));
  cfg["report"] = {{"rollout_stages", "last"}};
  files::write_text_atomic(d / "run/config.json", cfg.dump());
  ASSERT_EQ(test::run_lotus({"report", (d / "run").string()}).exit_code, 0);
  EXPECT_EQ(count(files::read_text(d / "run/report.html"), "src=\"data:image/gif;base64,"),
            6u);  // 3 tasks x 2, last stage
  // Not a run: non-zero exit, the error names the folder.
  auto bad = test::run_lotus({"report", (d / "nothing").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find((d / "nothing").string()), std::string::npos) << bad.err;
  fs::remove(d / "run/results.json");
  auto unfinished = test::run_lotus({"report", (d / "run").string()});
  EXPECT_EQ(unfinished.exit_code, 1);
  EXPECT_NE(unfinished.err.find("results.json: missing; the run has not finished"), std::string::npos)
      << unfinished.err;
}

TEST(ReportCommand, CompareWritesHtml) {
  test::TempDir d;
  test_fixture::write_run(d / "a");
  auto r = test::run_lotus({"compare", (d / "a").string(), "--out", (d / "cmp").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string page = files::read_text(d / "cmp/compare.html");
  EXPECT_NE(page.find("id=\"compare-table\""), std::string::npos);
  EXPECT_NE(page.find("data-suite=\"tabletop-test\" data-algo=\"lotus\" data-metric=\"fwt\""), std::string::npos);
  EXPECT_EQ(count(page, "<figure class=\"metric-chart\""), 3u);
}

// A real `lotus run --preset tiny` (three tasks in two stages) and its report: every input the
// report reads is there (no missing-input notes), and the page agrees with the run's files.
TEST(ReportCommand, ReportOfARealRun) {
  test::TempDir d;
  const fs::path run = d / "run";
  auto r = test::run_lotus({"run", "--preset", "tiny", "--algo", "lotus", "--out", run.string(), "--threads", "1",
                            "--quiet", "--set", "data.dir=" + (d / "datasets").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto rep = test::run_lotus({"report", run.string()});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  EXPECT_EQ(rep.out.find("missing inputs"), std::string::npos) << rep.out << rep.err;
  std::string page = files::read_text(run / "report.html");
  for (const char* id : {"summary", "results", "skills", "rollouts"})
    EXPECT_NE(page.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  EXPECT_EQ(page.find("<section id=\"missing\">"), std::string::npos);
  // The numbers are results.json's.
  config::Json res = config::Json::parse(files::read_text(run / "results.json"));
  for (const char* k : {"fwt", "nbt", "auc"}) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(page, m, std::regex(std::string("id=\"metric-") + k + "\" data-value=\"([^\"]+)\"")));
    EXPECT_DOUBLE_EQ(std::stod(m[1]), res[k].get<double>()) << k;
  }
  size_t cells = 0;
  for (const auto& row : res["success_matrix"])
    for (const auto& v : row) cells += !v.is_null();
  EXPECT_EQ(count(page, "<g class=\"cell\" data-row="), cells);
  // Every episode evaluation recorded after the last stage is embedded (eval.record per task).
  size_t gifs = 0;
  for (const auto& e : fs::directory_iterator(run / "stage_1/eval")) gifs += e.path().extension() == ".gif";
  config::Json cfg = config::Json::parse(files::read_text(run / "config.json"));
  EXPECT_EQ(gifs, 3u * cfg["eval"]["record"].get<size_t>());
  EXPECT_GT(gifs, 0u);
  EXPECT_EQ(count(page, "src=\"data:image/gif;base64,"), gifs);
  // The skill library: keyframes from the generated datasets, every segment on the map.
  auto lib = skills::SkillLibrary::load(run / "stage_1/library.h5");
  EXPECT_NE(page.find("id=\"feature-map\" data-points=\"" + std::to_string(lib.segments().size()) + "\""),
            std::string::npos);
  EXPECT_GE(count(page, "<image class=\"keyframe\""), 3u * 2);
}

// Headless Chromium renders the page; the screenshot must show the page, not a blank window.
TEST(ReportCommand, ChromiumScreenshotIsNotBlank) {
  std::string chromium;
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(c)) {
      chromium = c;
      break;
    }
  if (chromium.empty())
    GTEST_SKIP() << "Chromium is not installed (Debian package 'chromium'; scripts/bootstrap installs it)";
  test::TempDir d;
  test_fixture::write_run(d / "run");
  ASSERT_EQ(test::run_lotus({"report", (d / "run").string()}).exit_code, 0);
  const fs::path shot = d / "shot.png";
  std::string cmd = "timeout 90 " + chromium +
                    " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
                    " --disable-component-update --disable-sync --disable-quic --hide-scrollbars --user-data-dir=" +
                    (d / "profile").string() + " --screenshot=" + shot.string() + " --window-size=1280,2000 file://" +
                    (d / "run/report.html").string();
  auto r = test::run_shell(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(shot)) << r.err;
  sim::Image im = sim::read_png(shot);
  EXPECT_EQ(im.width, 1280);
  EXPECT_EQ(im.height, 2000);
  size_t non_white = 0;
  std::set<uint32_t> colours;
  for (size_t i = 0; i < im.rgb.size(); i += 3) {
    uint8_t a = im.rgb[i], b = im.rgb[i + 1], c = im.rgb[i + 2];
    if (a < 245 || b < 245 || c < 245) ++non_white;
    colours.insert(static_cast<uint32_t>(a) << 16 | b << 8 | c);
  }
  const double share = static_cast<double>(non_white) / (im.width * static_cast<double>(im.height));
  EXPECT_GT(share, 0.05) << "the screenshot is mostly white";
  EXPECT_GT(colours.size(), 200u) << "too few colours: text, charts and thumbnails should be visible";
  // The header bar (dark blue-grey) is drawn at the top.
  const uint8_t* top = im.rgb.data() + (static_cast<size_t>(20) * im.width + 640) * 3;
  EXPECT_LT(top[0] + top[1] + top[2], 3 * 80);
}

}  // namespace
}  // namespace lotus::eval
