// The run report and the comparison page, rendered from a run folder built in the test
// (report_fixture.h) and checked for structure, embedded images and numbers.
#include "lotus/eval/report.h"

#include <gtest/gtest.h>

#include <regex>

#include "eval/report_fixture.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/eval/compare.h"
#include "lotus/eval/report_html.h"
#include "lotus/eval/report_image.h"
#include "support/test_support.h"

namespace lotus::eval {
namespace {

namespace fx = test_fixture;
namespace fs = std::filesystem;

size_t count(const std::string& s, const std::string& needle) {
  size_t n = 0;
  for (size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + needle.size())) ++n;
  return n;
}

std::vector<std::smatch> matches(const std::string& s, const std::string& pattern) {
  std::regex re(pattern);
  std::vector<std::smatch> out;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it) out.push_back(*it);
  return out;
}

// The <section id="..."> element's text (up to its </section>).
std::string section(const std::string& page, const std::string& id) {
  size_t a = page.find("<section id=\"" + id + "\"");
  if (a == std::string::npos) return "";
  size_t b = page.find("</section>", a);
  return page.substr(a, b - a);
}

// Whether one of the report's notes contains `what`.
bool noted(const std::vector<std::string>& notes, const std::string& what) {
  for (const auto& n : notes)
    if (n.find(what) != std::string::npos) return true;
  return false;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override { fx::write_run(run_); }
  test::TempDir tmp_;
  fs::path run_ = tmp_ / "run";
  ReportConfig cfg_;
};

TEST_F(ReportTest, SectionsPresentAndSelfContained) {
  std::vector<std::string> notes;
  std::string page = render_report(run_, cfg_, &notes);
  EXPECT_TRUE(notes.empty()) << notes[0];
  for (const char* id : {"summary", "results", "skills", "training", "rollouts"})
    EXPECT_FALSE(section(page, id).empty()) << "section " << id;
  EXPECT_EQ(page.find("id=\"missing\""), std::string::npos);
  // Nothing to fetch: every src/href is a data URI or an in-page anchor; no scripts or stylesheets.
  auto refs = matches(page, "(src|href)=\"([^\"]*)\"");
  ASSERT_GT(refs.size(), 10u);
  for (const auto& m : refs) {
    std::string v = m[2];
    EXPECT_TRUE(v.rfind("data:", 0) == 0 || v.rfind("#", 0) == 0) << v.substr(0, 80);
  }
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_EQ(page.find("url(http"), std::string::npos);
  EXPECT_EQ(page.find("@import"), std::string::npos);
  // Run summary.
  std::string s = section(page, "summary");
  EXPECT_NE(s.find("<span id=\"run-suite\">tabletop-test</span>"), std::string::npos);
  EXPECT_NE(s.find("<span id=\"run-algo\">lotus</span>"), std::string::npos);
  EXPECT_NE(s.find("<span id=\"run-seed\">3</span>"), std::string::npos);
  EXPECT_NE(s.find("<code id=\"run-git\">0123abcd4567</code>"), std::string::npos);
  EXPECT_NE(s.find("<details id=\"config\">"), std::string::npos);
  EXPECT_NE(s.find("put the bowl in the drawer"), std::string::npos);
  // Wall time per phase = the sums of state.json's units.
  auto phase = [&](const char* p) {
    auto m = matches(s, std::string("data-phase=\"") + p + "\" data-seconds=\"([^\"]+)\"");
    return m.size() == 1 ? std::stod(m[0][1]) : -1.0;
  };
  EXPECT_DOUBLE_EQ(phase("datagen"), 7.5);
  EXPECT_DOUBLE_EQ(phase("discovery"), 4.0);
  EXPECT_DOUBLE_EQ(phase("training"), 45.0);
  EXPECT_DOUBLE_EQ(phase("evaluation"), 13.0);
}

TEST_F(ReportTest, NumbersEqualResultsJson) {
  std::string page = render_report(run_, cfg_);
  config::Json res = config::Json::parse(files::read_text(run_ / "results.json"));
  for (const char* k : {"fwt", "nbt", "auc"}) {
    auto m = matches(page, std::string("id=\"metric-") + k + "\" data-value=\"([^\"]+)\">([^<]+)<");
    ASSERT_EQ(m.size(), 1u) << k;
    EXPECT_DOUBLE_EQ(std::stod(m[0][1]), res[k].get<double>()) << k;
    EXPECT_EQ(m[0][2].str(), html::percent(res[k].get<double>())) << k;
  }
  // Hand-computed from the fixture's matrix (paper formulas): FWT = (0.75 + 0.5 + 1) / 3,
  // NBT = ((0.75 - 0.25) + 0 + 0) / 3, AUC = ((0.75 + 0.25) / 2 + 0.5 + 1) / 3.
  EXPECT_NEAR(res["fwt"].get<double>(), 0.75, 1e-12);
  EXPECT_NE(page.find(">75.0<"), std::string::npos);
  EXPECT_NE(page.find(">16.7<"), std::string::npos);
  EXPECT_NE(page.find(">66.7<"), std::string::npos);
  // Every heatmap cell carries its exact rate; unset cells are the tasks not learned yet.
  auto cells = matches(page, "<g class=\"cell\" data-row=\"(\\d+)\" data-col=\"(\\d+)\" data-value=\"([^\"]+)\">");
  const auto& mat = res["success_matrix"];
  int set_cells = 0;
  for (const auto& row : mat)
    for (const auto& v : row) set_cells += !v.is_null();
  ASSERT_EQ(static_cast<int>(cells.size()), set_cells);
  for (const auto& c : cells) {
    int r = std::stoi(c[1]), j = std::stoi(c[2]);
    ASSERT_FALSE(mat[r][j].is_null());
    EXPECT_DOUBLE_EQ(std::stod(c[3]), mat[r][j].get<double>());
  }
  EXPECT_EQ(count(page, "<g class=\"cell empty\""), 1u);  // task 2 before stage 1
  // Per-task metrics table = results.json per_task.
  for (const auto& p : res["per_task"]) {
    std::string task = p["task"];
    size_t a = page.find("<tr data-task=\"" + task + "\">");
    ASSERT_NE(a, std::string::npos) << task;
    std::string row = page.substr(a, page.find("</tr>", a) - a);
    auto vals = matches(row, "data-value=\"([^\"]+)\"");
    ASSERT_EQ(vals.size(), 5u) << row;  // own stage, last stage, fwt, nbt, auc
    EXPECT_DOUBLE_EQ(std::stod(vals[2][1]), p["fwt"].get<double>());
    EXPECT_DOUBLE_EQ(std::stod(vals[3][1]), p["nbt"].get<double>());
    EXPECT_DOUBLE_EQ(std::stod(vals[4][1]), p["auc"].get<double>());
  }
  // The success curves: one series per task, points from its own stage on.
  EXPECT_EQ(count(section(page, "results"), "<g class=\"series\">"), 3u);
}

TEST_F(ReportTest, SkillLibrarySection) {
  std::string page = render_report(run_, cfg_);
  std::string s = section(page, "skills");
  ASSERT_FALSE(s.empty());
  // Skills per stage: 3 new at the base stage, then 1 new (skill 3) with skill 1 reused.
  EXPECT_NE(s.find("<tr data-stage=\"0\" data-skills=\"3\" data-new=\"3\">"), std::string::npos);
  EXPECT_NE(s.find("<tr data-stage=\"1\" data-skills=\"4\" data-new=\"1\">"), std::string::npos);
  EXPECT_NE(s.find("id=\"silhouette-sweep\""), std::string::npos);
  // Discovery quality from stage_0/discovery.json (stage 1 has none).
  EXPECT_NE(s.find("<td class=\"num\">0.80</td><td class=\"num\">0.50</td></tr>"), std::string::npos);
  EXPECT_NE(s.find("<td></td><td></td></tr>"), std::string::npos);
  EXPECT_NE(s.find("stage_1/discovery.json"), std::string::npos);
  // Timelines: demos_per_task demos per task; keyframes at every segment start plus the last frame.
  EXPECT_EQ(count(s, "<div class=\"timeline\""), static_cast<size_t>(3 * cfg_.demos_per_task));
  size_t keyframes = 0;
  for (int j = 0; j < 3; ++j)
    for (int d = 0; d < std::min(cfg_.demos_per_task, fx::kDemos); ++d) keyframes += fx::demo_segments(j, d).size() + 1;
  EXPECT_EQ(count(s, "<image class=\"keyframe\""), keyframes);
  // A thumbnail is the dataset's upright frame, resized: decode one and compare with the source.
  auto thumbs = matches(s,
                        "<image class=\"keyframe\" x=\"[^\"]+\" y=\"0\" width=\"(\\d+)\" height=\"\\d+\" "
                        "href=\"data:image/png;base64,([^\"]+)\"");
  ASSERT_FALSE(thumbs.empty());
  files::write_text_atomic(tmp_ / "thumb.png", html::base64_decode(thumbs[0][2].str()));
  sim::Image t = sim::read_png(tmp_ / "thumb.png");
  EXPECT_EQ(t.width, cfg_.thumbnail_size);
  sim::Image want = resize_area(fx::frame_image(0, 0, 0), cfg_.thumbnail_size, cfg_.thumbnail_size);
  EXPECT_EQ(t.rgb, want.rgb);  // upright (the square is at the top)
  // Segment spans carry their skill.
  EXPECT_GE(count(s, "<rect class=\"span\" data-skill=\"3\""), 3u);
  // The PCA map draws every segment (9 + 6 + 9), rings for the stage-1 task.
  EXPECT_NE(s.find("id=\"feature-map\" data-points=\"24\""), std::string::npos);
  EXPECT_EQ(count(s, "fill=\"#ffffff\" stroke="), 9u);
}

// The training section: one row per stage for the skills, one per other unit with its selection
// rule and kept epoch, and the selection rollouts' curves.
TEST_F(ReportTest, TrainingSectionShowsUnitsAndSelectionCurves) {
  std::string page = render_report(run_, cfg_);
  std::string s = section(page, "training");
  ASSERT_FALSE(s.empty());
  EXPECT_NE(s.find("<td>skills</td><td>3 trained</td>"), std::string::npos) << s;
  EXPECT_NE(s.find("<td>skills</td><td>1 copied, 3 trained</td>"), std::string::npos) << s;
  EXPECT_EQ(count(s, "<td>meta</td>"), 2u);
  EXPECT_EQ(count(s, "<td>rollout</td><td class=\"num\">2 of 4</td>"), 2u) << s;
  EXPECT_NE(s.find("id=\"selection-curves\""), std::string::npos);
  EXPECT_EQ(count(s, "<polyline"), 2u) << "one curve per stage";
  // A damaged training.json is named, and the rest of the report still renders.
  files::write_text_atomic(run_ / "stage_1/training.json", "{\"units\": [{\"unit\": \"meta\", \"curve\": 3}]}");
  std::vector<std::string> notes;
  page = render_report(run_, cfg_, &notes);
  EXPECT_TRUE(noted(notes, "stage_1/training.json could not be read")) << (notes.empty() ? "" : notes[0]);
  EXPECT_FALSE(section(page, "rollouts").empty());
}

TEST_F(ReportTest, RolloutsEmbedGifsWithOutcomeAndSkills) {
  std::string page = render_report(run_, cfg_);
  std::string s = section(page, "rollouts");
  // own_and_last: t0 and t1 at stages 0 and 1, t2 at stage 1 -> 5 (task, stage) pairs x 2 episodes.
  auto gifs = matches(s, "src=\"data:image/gif;base64,([^\"]+)\"");
  EXPECT_EQ(gifs.size(), 10u);
  // The embedded bytes are the recorded file.
  EXPECT_EQ(html::base64_decode(gifs[0][1].str()), files::read_text(run_ / "stage_0/eval/pick_up_the_bowl_ep0.gif"));
  // A success and a failure are picked first: t0 after stage 0 succeeds in episodes 0-2 of 4.
  size_t t0 = s.find("data-task=\"pick_up_the_bowl\"");
  ASSERT_NE(t0, std::string::npos);
  std::string block = s.substr(t0, s.find("data-task=\"open_the_drawer\"") - t0);
  EXPECT_NE(block.find("data-episode=\"0\" data-stage=\"0\" data-success=\"true\""), std::string::npos);
  EXPECT_NE(block.find("data-episode=\"3\" data-stage=\"0\" data-success=\"false\""), std::string::npos);
  EXPECT_NE(block.find("data-episode=\"1\" data-stage=\"1\" data-success=\"false\""), std::string::npos);
  EXPECT_EQ(count(s, "class=\"episode success\""), 6u);  // one per (task, stage), two for t2
  EXPECT_EQ(count(s, "class=\"episode failure\""), 4u);  // t2 never fails
  // The chosen-skill strip: t2 uses skill 1 then skill 3.
  size_t t2 = s.find("data-task=\"put_the_bowl_in_the_drawer\"");
  std::string b2 = s.substr(t2);
  EXPECT_NE(b2.find("<rect class=\"span\" data-skill=\"1\" x=\"8.00\""), std::string::npos);
  EXPECT_NE(b2.find("<rect class=\"span\" data-skill=\"3\""), std::string::npos);

  // Fewer episodes and every stage when configured.
  cfg_.episodes_per_task = 1;
  cfg_.rollout_stages = "all";
  std::string p1 = render_report(run_, cfg_);
  EXPECT_EQ(matches(section(p1, "rollouts"), "src=\"data:image/gif").size(), 5u);
  // The size budget: nothing fits in 0 MiB, and the page says so.
  cfg_.max_embedded_mib = 0;
  std::vector<std::string> notes;
  std::string p0 = render_report(run_, cfg_, &notes);
  EXPECT_EQ(count(p0, "data:image/gif"), 0u);
  EXPECT_NE(p0.find("report.max_embedded_mib"), std::string::npos);
  EXPECT_EQ(notes.size(), 5u);
}

TEST_F(ReportTest, FlatBaselineSaysNotApplicable) {
  test::TempDir other;
  fs::path run = other / "er";
  fx::write_run(run, {"er", false});
  std::vector<std::string> notes;
  std::string page = render_report(run, cfg_, &notes);
  EXPECT_TRUE(notes.empty());
  std::string s = section(page, "skills");
  EXPECT_NE(s.find("id=\"skills-na\""), std::string::npos);
  EXPECT_NE(s.find("Not applicable: <code>er</code> learns a flat policy"), std::string::npos);
  EXPECT_EQ(s.find("<image"), std::string::npos);
  std::string r = section(page, "rollouts");
  EXPECT_NE(r.find("Chosen skills: not applicable"), std::string::npos);
  EXPECT_EQ(count(r, "data:image/gif"), 10u);
  EXPECT_EQ(r.find("class=\"span\""), std::string::npos);
}

TEST_F(ReportTest, MissingOptionalFilesAreNamed) {
  fs::remove(run_ / "state.json");
  fs::remove(run_ / "run_info.json");
  fs::remove(run_ / "stage_0/library.h5");
  fs::remove(run_ / "stage_1/eval/open_the_drawer.json");
  for (int e = 0; e < fx::kEpisodes; ++e)
    fs::remove(run_ / ("stage_1/eval/put_the_bowl_in_the_drawer_ep" + std::to_string(e) + ".gif"));
  fs::remove(tmp_ / "datasets/open_the_drawer.hdf5");
  files::write_text_atomic(run_ / "stage_0/eval/pick_up_the_bowl_ep0.gif", "not a gif");
  std::vector<std::string> notes;
  std::string page = render_report(run_, cfg_, &notes);
  EXPECT_TRUE(noted(notes, "state.json is missing: wall time per phase not shown"));
  EXPECT_TRUE(noted(notes, "run_info.json is missing"));
  EXPECT_TRUE(noted(notes, "stage_0/library.h5 is missing"));
  EXPECT_TRUE(noted(notes, "stage_1/eval/open_the_drawer.json is missing"));
  EXPECT_TRUE(noted(notes, "no recorded episodes stage_1/eval/put_the_bowl_in_the_drawer_ep<i>.gif"));
  EXPECT_TRUE(noted(notes, "../datasets/open_the_drawer.hdf5 of task open_the_drawer not found"));
  EXPECT_TRUE(noted(notes, "stage_0/eval/pick_up_the_bowl_ep0.gif: not a GIF image"));
  EXPECT_NE(page.find("<section id=\"missing\">"), std::string::npos);
  for (const auto& n : notes) EXPECT_NE(page.find(html::escape(n)), std::string::npos) << n;
  // The rest is still there: the final library draws timelines (without thumbnails for the task
  // whose dataset is gone) and the map.
  std::string s = section(page, "skills");
  EXPECT_EQ(count(s, "<div class=\"timeline\""), 9u);
  EXPECT_EQ(count(s, "<image class=\"keyframe\""), 24u);  // t0 and t2: (3 segment starts + the last frame) x 3 demos
}

TEST_F(ReportTest, EpisodesNotRecordedBeforeTheLastStageAreNotMissing) {
  // lotus run records GIFs after the last stage only unless eval.record_all_stages is set.
  config::Json cfg = config::Json::parse(files::read_text(run_ / "config.json"));
  cfg["eval"]["record_all_stages"] = false;
  files::write_text_atomic(run_ / "config.json", cfg.dump());
  for (const auto& e : fs::directory_iterator(run_ / "stage_0/eval"))
    if (e.path().extension() == ".gif") fs::remove(e.path());
  std::vector<std::string> notes;
  std::string page = render_report(run_, cfg_, &notes);
  EXPECT_TRUE(notes.empty()) << notes[0];
  std::string s = section(page, "rollouts");
  EXPECT_EQ(count(s, "Episodes were not recorded after this stage"), 2u);
  EXPECT_EQ(count(s, "data:image/gif"), 6u);
  // Outcomes and chosen skills of stage 0 are still shown, from eval/<task>.json.
  EXPECT_NE(s.find("data-episode=\"0\" data-stage=\"0\" data-success=\"true\""), std::string::npos);
}

TEST_F(ReportTest, WithoutPlanJsonTheConfigNamesTheRun) {
  fs::remove(run_ / "plan.json");
  std::vector<std::string> notes;
  std::string page = render_report(run_, cfg_, &notes);
  EXPECT_NE(page.find("<span id=\"run-suite\">tabletop-test</span>"), std::string::npos);
  EXPECT_NE(page.find("<span id=\"run-algo\">lotus</span>"), std::string::npos);
  EXPECT_EQ(page.find("id=\"skills-na\""), std::string::npos);  // lotus is hierarchical
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("plan.json is missing"), std::string::npos) << notes[0];
  EXPECT_EQ(count(page, "plan.json gives no dataset for task"), 2u * 3);  // note in the section and in the list
  EXPECT_EQ(count(page, "<image class=\"keyframe\""), 0u);
}

TEST_F(ReportTest, NotARunIsAnError) {
  auto expect_error = [&](const fs::path& dir, const std::string& text) {
    try {
      render_report(dir, cfg_);
      ADD_FAILURE() << "no error for " << dir;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  expect_error(tmp_ / "nothing", (tmp_ / "nothing").string() + ": no such run folder");
  expect_error(run_ / "results.csv", "results.csv: not a folder");
  files::ensure_dir(tmp_ / "empty");
  expect_error(tmp_ / "empty", "empty: not a lotus run folder");
  files::write_text_atomic(run_ / "results.json", "{\"tasks\": [\"a\"]");
  expect_error(run_, (run_ / "results.json").string() + ": not valid JSON");
  files::write_text_atomic(run_ / "results.json",
                           "{\"tasks\": [\"a\"], \"task_stage\": [0], \"success_matrix\": [[0.5]]}");
  expect_error(run_, (run_ / "results.json").string() + ": missing number 'fwt'");
  files::write_text_atomic(run_ / "results.json", "{\"tasks\": [\"a\"], \"success_matrix\": [[0.5]]}");
  expect_error(run_, "results.json: results: missing key 'task_stage'");
  fs::remove(run_ / "results.json");
  expect_error(run_, (run_ / "results.json").string() + ": missing; the run has not finished (state.json lists");
}

TEST_F(ReportTest, TaskNamesThatAreNotFileNamesAreRefused) {
  // results.json's task names become stage_<c>/eval/<task>.json: a crafted name must not open a
  // file outside the run folder.
  files::write_text_atomic(tmp_ / "outside/secret.json", "{\"episodes\": []}");
  config::Json res = config::Json::parse(files::read_text(run_ / "results.json"));
  for (const std::string bad : {"../../outside/secret", "a/b", "..", ""}) {
    res["tasks"][1] = bad;
    files::write_text_atomic(run_ / "results.json", res.dump());
    try {
      render_report(run_, cfg_);
      ADD_FAILURE() << "no error for task name '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("results.json: tasks[1]: name"), std::string::npos) << e.what();
    }
  }
}

TEST_F(ReportTest, DeeplyNestedJsonIsAnUnreadableFileNotACrash) {
  // A discovery.json nested 200,000 deep segfaulted `lotus report` (stack overflow).
  const std::string deep = "{\"k\": " + std::string(200000, '[') + std::string(200000, ']') + "}";
  for (const std::string name : {"stage_0/discovery.json", "stage_0/training.json", "state.json", "run_info.json",
                                 "plan.json", "stage_1/eval/open_the_drawer.json"}) {
    const std::string before = files::read_text(run_ / name);
    files::write_text_atomic(run_ / name, deep);
    std::string page;
    EXPECT_NO_THROW(page = render_report(run_, cfg_)) << name;
    EXPECT_NE(page.find("could not be read (not valid JSON (or nested more than 64 levels deep))"), std::string::npos)
        << name;
    files::write_text_atomic(run_ / name, before);
  }
  files::write_text_atomic(run_ / "results.json", deep);
  try {
    render_report(run_, cfg_);
    ADD_FAILURE() << "no error for a deeply nested results.json";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("results.json: not valid JSON"), std::string::npos) << e.what();
  }
}

TEST_F(ReportTest, PlanDatasetsOutsideTheRunAndItsDataDirAreNotOpened) {
  config::Json plan = config::Json::parse(files::read_text(run_ / "plan.json"));
  plan["tasks"][0]["dataset"] = "/etc/passwd";
  fs::copy_file(tmp_ / "datasets/open_the_drawer.hdf5", tmp_ / "elsewhere.hdf5");
  plan["tasks"][1]["dataset"] = (tmp_ / "elsewhere.hdf5").string();  // a real dataset, outside both folders
  files::write_text_atomic(run_ / "plan.json", plan.dump());
  std::vector<std::string> notes;
  std::string page = render_report(run_, cfg_, &notes);
  EXPECT_TRUE(
      noted(notes, "plan.json names /etc/passwd as the dataset of task pick_up_the_bowl, not an .hdf5 / .h5 file"));
  EXPECT_TRUE(
      noted(notes, "elsewhere.hdf5 of task open_the_drawer lies outside the run folder and the run's data.dir"));
  // The third task's dataset (relative, inside data.dir) still gives thumbnails.
  EXPECT_GT(count(section(page, "skills"), "<image class=\"keyframe\""), 0u);
}

TEST_F(ReportTest, WriteReportIsAtomic) {
  ReportResult res = write_report(run_, cfg_);
  EXPECT_EQ(res.path, run_ / "report.html");
  EXPECT_EQ(fs::file_size(res.path), res.bytes);
  for (const auto& e : fs::directory_iterator(run_))
    EXPECT_EQ(e.path().filename().string().find("lotus-tmp"), std::string::npos) << e.path();
  ReportResult other = write_report(run_, cfg_, tmp_ / "elsewhere/r.html");
  EXPECT_TRUE(fs::exists(tmp_ / "elsewhere/r.html"));
  EXPECT_GT(other.bytes, 10000u);
}

TEST(ComparePage, TableAndBarsWithWhiskers) {
  test::TempDir d;
  std::vector<RunResult> runs = {{d / "a1", "goal", "lotus", 1, 0.5, 0.2, 0.4},
                                 {d / "a2", "goal", "lotus", 2, 0.7, 0.4, 0.6},
                                 {d / "a3", "goal", "lotus", 3, 0.6, 0.3, 0.5},
                                 {d / "b1", "goal", "er", 1, 0.4, 0.1, 0.3}};
  files::write_text_atomic(d / "a1/report.html", "<html></html>");
  auto rows = aggregate(runs);
  fs::path page_path = write_compare_page(d / "cmp", rows, runs);
  EXPECT_EQ(page_path, d / "cmp/compare.html");
  std::string page = files::read_text(page_path);
  // Table cells: mean and s.e. of lotus FWT over 3 seeds = 0.6 +- 0.1/sqrt(3).
  auto cell =
      matches(page,
              "data-suite=\"goal\" data-algo=\"lotus\" data-metric=\"fwt\" data-mean=\"([^\"]+)\" data-se=\"([^\"]+)\" "
              "data-runs=\"3\">([^<]+)<");
  ASSERT_EQ(cell.size(), 1u);
  EXPECT_NEAR(std::stod(cell[0][1]), 0.6, 1e-12);
  EXPECT_NEAR(std::stod(cell[0][2]), 0.1 / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(cell[0][3].str(), "60.0 \u00b1 5.8 ");
  // One run (er): its mean alone, no standard error.
  auto single = matches(page, "data-algo=\"er\" data-metric=\"fwt\" [^>]*data-runs=\"1\">([^<]+)<");
  ASSERT_EQ(single.size(), 1u);
  EXPECT_EQ(single[0][1].str(), "40.0 ");
  // Best per row in bold: lotus for FWT and AUC, er for NBT (lower is better).
  EXPECT_NE(page.find("class=\"num best\" data-suite=\"goal\" data-algo=\"lotus\" data-metric=\"fwt\""),
            std::string::npos);
  EXPECT_NE(page.find("class=\"num best\" data-suite=\"goal\" data-algo=\"er\" data-metric=\"nbt\""),
            std::string::npos);
  EXPECT_NE(page.find("class=\"num best\" data-suite=\"goal\" data-algo=\"lotus\" data-metric=\"auc\""),
            std::string::npos);
  // Columns in the paper's order: er before lotus.
  EXPECT_LT(page.find("<th class=\"num\">er</th>"), page.find("<th class=\"num\">lotus</th>"));
  // One chart per metric, a bar per algorithm; whiskers only where there is more than one seed.
  EXPECT_EQ(count(page, "<figure class=\"metric-chart\""), 3u);
  EXPECT_EQ(count(page, "<g class=\"bar\""), 6u);
  EXPECT_EQ(count(page, "<line class=\"whisker\""), 3u);
  auto bars = matches(page, "<g class=\"bar\" data-label=\"lotus\" data-value=\"([^\"]+)\" data-error=\"([^\"]+)\"");
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_NEAR(std::stod(bars[1][1]), 0.3, 1e-12);  // NBT
  // Runs listed, with a relative link to the report that exists.
  EXPECT_EQ(count(page, "<tr><td>goal</td><td>lotus</td>"), 3u);
  EXPECT_EQ(count(page, "<tr><td>goal</td><td>er</td>"), 1u);
  EXPECT_NE(page.find("<a href=\"../a1/report.html\">report</a>"), std::string::npos);
  for (const auto& m : matches(page, "(src|href)=\"([^\"]*)\"")) {
    std::string v = m[2];
    EXPECT_TRUE(v[0] == '#' || v == "../a1/report.html") << v;
  }
}

}  // namespace
}  // namespace lotus::eval
