// lotus discover: features -> temporal segmentation -> clustering into skills for the datasets
// given, creating (base stage) or extending (lifelong stage) a skill library file. Prints a table per
// task and, when the datasets carry ground-truth primitive ids, the discovery quality scores.
#include <iostream>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/features/feature_extractor.h"
#include "lotus/skills/dataset_demos.h"
#include "lotus/skills/skill_discovery.h"

namespace lotus::app {
namespace {

std::string join_ints(const std::vector<int>& v) {
  std::vector<std::string> s;
  for (int x : v) s.push_back(std::to_string(x));
  return strings::join(s, " ");
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  struct Opts {
    std::vector<std::string> data;
    std::string stage = "base", library;
    int demos = 0, tolerance = -1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sub.add_option("--data", o->data, "dataset files or folders of *.hdf5 (one task each)")->required();
  sub.add_option("--stage", o->stage, "base: a new library from these tasks; lifelong: add them to --library")
      ->check(CLI::IsMember({"base", "lifelong"}));
  sub.add_option("--library", o->library, "skill library file (written; read first for --stage lifelong)")->required();
  sub.add_option("--demos", o->demos, "use the first N demos of each dataset (default: all)");
  sub.add_option("--tolerance", o->tolerance,
                 "boundary match tolerance in frames (default: the stage's segmentation window)");
  sub.add_flag("--json", o->json, "print the result as JSON instead of tables");
  sub.callback([=] {
    Context ctx = prepare(*common);
    const auto& cfg = ctx.cfg;
    auto paths = data::expand_dataset_paths(o->data);
    auto extractor = features::make_extractor(cfg.features);
    auto loaded = skills::load_dataset_tasks(paths, *extractor, cfg.features, o->demos);
    std::vector<skills::TaskDemos> tasks;
    for (auto& t : loaded) tasks.push_back(std::move(t.demos));
    const std::string suite = loaded.front().suite;

    skills::StageReport report;
    skills::SkillLibrary lib;
    if (o->stage != "base") {
      lib = skills::SkillLibrary::load(o->library);
      lib.check_compatible(suite, extractor->id(), o->library);
    }
    const int stage = o->stage == "base" ? 0 : lib.num_stages();
    const skills::SegmentationConfig seg = skills::segmentation_for_stage(cfg.segmentation, stage);
    skills::DiscoveryOptions opt{seg, cfg.clustering, derive_seed(cfg.seed, "discover")};
    if (o->stage == "base")
      lib = skills::discover_base(tasks, {suite, extractor->id(), extractor->dim(), cfg.clustering.segment_feature},
                                  opt, &report);
    else
      skills::discover_lifelong(lib, tasks, stage, opt, &report);
    lib.save(o->library);

    const int tol = o->tolerance >= 0 ? o->tolerance : seg.window;
    const skills::DiscoveryQuality q = skills::discovery_quality(lib, tasks, tol);
    config::Json j = {{"library", o->library},          {"suite", suite},
                      {"extractor", extractor->id()},   {"stage", report.stage},
                      {"num_skills", lib.num_skills()}, {"new_skills", report.new_skills},
                      {"segments", report.segments},    {"segments_before_merge", report.segments_before_merge},
                      {"seconds", report.seconds}};
    if (!report.sweep.empty()) {
      j["k"] = report.k;
      j["sweep"] = skills::sweep_json(report.sweep);
    }
    config::Json jt = config::Json::array();
    for (const auto& t : tasks) {
      config::Json td = {{"task", t.task}, {"demos", config::Json::array()}};
      for (const auto& d : t.demos) {
        config::Json seg = config::Json::array();
        for (const auto& s : lib.segments_of_demo(t.task, d.demo)) seg.push_back({s.start, s.end, s.skill});
        td["demos"].push_back({{"demo", d.demo}, {"frames", d.features.rows()}, {"segments", seg}});
      }
      auto tq = skills::discovery_quality(lib, {t}, tol);
      if (tq.available) td["quality"] = skills::to_json(tq);
      jt.push_back(td);
    }
    j["tasks"] = jt;
    config::Json js = config::Json::array();
    for (const auto& [k, segs] : lib.partitions()) {
      int64_t frames = 0;
      for (const auto& s : segs) frames += s.length();
      js.push_back({{"id", k},
                    {"stage", lib.skills()[k].stage},
                    {"first_task", lib.skills()[k].first_task},
                    {"segments", segs.size()},
                    {"frames", frames}});
    }
    j["skills"] = js;
    if (q.available) j["quality"] = skills::to_json(q);

    if (o->json) {
      std::cout << j.dump(2) << "\n";
    } else {
      for (const auto& t : tasks) {
        auto tq = skills::discovery_quality(lib, {t}, tol);
        std::cout << "task " << t.task << " (" << t.demos.size() << " demos)";
        if (tq.available) std::cout << strings::format(": ARI %.3f, boundary F1 %.3f", tq.ari, tq.boundary_f1);
        std::cout << "\n";
        strings::Table table({"demo", "frames", "segments", "skill sequence", "boundaries"});
        for (const auto& d : t.demos) {
          auto segs = lib.segments_of_demo(t.task, d.demo);
          std::vector<int> starts;
          for (const auto& s : segs)
            if (s.start > 0) starts.push_back(s.start);
          table.add_row({std::to_string(d.demo), std::to_string(d.features.rows()), std::to_string(segs.size()),
                         join_ints(lib.skill_sequence(t.task, d.demo)), join_ints(starts)});
        }
        std::cout << table.str() << "\n";
      }
      strings::Table st({"skill", "stage", "first task", "segments", "frames"});
      for (const auto& s : js)
        st.add_row({std::to_string(s["id"].get<int>()), std::to_string(s["stage"].get<int>()),
                    s["first_task"].get<std::string>(), std::to_string(s["segments"].get<size_t>()),
                    std::to_string(s["frames"].get<int64_t>())});
      std::cout << "skills (" << lib.num_skills() << ", " << report.new_skills.size() << " new in stage "
                << report.stage << ")\n"
                << st.str();
      if (!report.sweep.empty()) {
        std::vector<std::string> sw;
        for (const auto& e : report.sweep) sw.push_back(strings::format("%d:%.3f", e.k, e.silhouette));
        std::cout << "silhouette sweep (K:value): " << strings::join(sw, " ") << " -> K_1 = " << report.k << "\n";
      }
      if (q.available)
        std::cout << strings::format(
            "quality vs ground-truth primitives (%lld frames): ARI %.3f, boundary precision "
            "%.3f recall %.3f F1 %.3f (tolerance %d frames)\n",
            (long long)q.frames, q.ari, q.boundary_precision, q.boundary_recall, q.boundary_f1, tol);
      std::cout << "library: " << o->library << " (" << extractor->id() << ")\n";
    }
    if (!common->out.empty()) {
      ctx.write_run_info(common->out);
      files::write_text_atomic(std::filesystem::path(common->out) / "discovery.json", j.dump(2) + "\n");
    }
  });
}

Registrar reg{
    {"discover", "discover skills in datasets: segment demos, cluster segments, write the skill library", setup}};

}  // namespace
}  // namespace lotus::app
