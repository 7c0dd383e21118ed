// The comparison page of `lotus compare` (report.h): Table 1 of the paper and bar charts.
#include <algorithm>
#include <cmath>
#include <map>

#include "lotus/core/files.h"
#include "lotus/core/run_info.h"
#include "lotus/core/strings.h"
#include "lotus/eval/report.h"
#include "lotus/eval/report_html.h"
#include "lotus/eval/report_svg.h"

namespace lotus::eval {

namespace fs = std::filesystem;
using html::escape;
using strings::format;

namespace {

struct MetricDef {
  const char* key;
  const char* label;
  bool higher_is_better;
};
const MetricDef kMetrics[] = {
    {"fwt", "FWT (\u2191)", true}, {"nbt", "NBT (\u2193)", false}, {"auc", "AUC (\u2191)", true}};

double mean_of(const Aggregate& a, const std::string& k) {
  return k == "fwt" ? a.fwt_mean : k == "nbt" ? a.nbt_mean : a.auc_mean;
}
double se_of(const Aggregate& a, const std::string& k) {
  return k == "fwt" ? a.fwt_se : k == "nbt" ? a.nbt_se : a.auc_se;
}

// "60.0 \u00b1 5.8" over seeds; one run has no spread to show, so its mean alone (as lotus compare's table).
std::string mean_pm(double mean, double se, int runs) {
  return runs > 1 ? html::percent(mean) + " \u00b1 " + html::percent(se) : html::percent(mean);
}

// A link from the page folder to a run's report.html, when the report exists.
std::string report_link(const fs::path& run_dir, const fs::path& page_dir) {
  fs::path report = run_dir / "report.html";
  if (!fs::exists(report)) return "";
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(report), fs::absolute(page_dir), ec);
  std::string href =
      ec || rel.empty() ? "file://" + fs::absolute(report).lexically_normal().string() : rel.generic_string();
  return "<a href=\"" + escape(href) + "\">report</a>";
}

}  // namespace

std::string render_compare_page(const std::vector<Aggregate>& rows, const std::vector<RunResult>& runs,
                                const fs::path& page_dir) {
  // Columns in the order aggregate() sorted the rows (paper order within a suite).
  std::vector<std::string> algos, suites;
  for (const auto& a : rows) {
    if (std::find(algos.begin(), algos.end(), a.algo) == algos.end()) algos.push_back(a.algo);
    if (std::find(suites.begin(), suites.end(), a.suite) == suites.end()) suites.push_back(a.suite);
  }
  auto find = [&](const std::string& suite, const std::string& algo) -> const Aggregate* {
    for (const auto& a : rows)
      if (a.suite == suite && a.algo == algo) return &a;
    return nullptr;
  };
  std::map<std::string, int> algo_color;
  for (size_t i = 0; i < algos.size(); ++i) algo_color[algos[i]] = static_cast<int>(i);

  std::string s = html::page_begin("LOTUS comparison");
  s += "<header class=\"top\"><h1>Lifelong runs compared</h1><div class=\"sub\">" +
       format("%zu runs, %zu suites, %zu algorithms", runs.size(), suites.size(), algos.size()) +
       "</div><nav><a href=\"#table\">Table</a><a href=\"#charts\">Charts</a><a "
       "href=\"#runs\">Runs</a></nav></header>\n<main>\n";

  s += "<section id=\"table\"><h2>Success metrics (mean \u00b1 standard error over seeds)</h2>\n<table "
       "id=\"compare-table\"><tr>"
       "<th>suite</th><th>metric</th>";
  for (const auto& a : algos) s += "<th class=\"num\">" + escape(a) + "</th>";
  s += "</tr>\n";
  for (const auto& suite : suites)
    for (const auto& m : kMetrics) {
      // The best mean of the row is bold, as in the paper.
      double best = m.higher_is_better ? -1e300 : 1e300;
      for (const auto& algo : algos)
        if (const Aggregate* a = find(suite, algo))
          best = m.higher_is_better ? std::max(best, mean_of(*a, m.key)) : std::min(best, mean_of(*a, m.key));
      s += std::string("<tr><td>") + (&m == &kMetrics[0] ? escape(suite) : "") + "</td><td>" + m.label + "</td>";
      for (const auto& algo : algos) {
        const Aggregate* a = find(suite, algo);
        if (!a) {
          s += "<td class=\"num\">\u2013</td>";
          continue;
        }
        double mean = mean_of(*a, m.key), se = se_of(*a, m.key);
        bool is_best = algos.size() > 1 && std::abs(mean - best) < 1e-12;
        s += format(
            "<td class=\"num%s\" data-suite=\"%s\" data-algo=\"%s\" data-metric=\"%s\" data-mean=\"%s\" data-se=\"%s\" "
            "data-runs=\"%d\">%s <span class=\"note\">(n=%d)</span></td>",
            is_best ? " best" : "", escape(suite).c_str(), escape(algo).c_str(), m.key, html::exact(mean).c_str(),
            html::exact(se).c_str(), a->runs, mean_pm(mean, se, a->runs).c_str(), a->runs);
      }
      s += "</tr>\n";
    }
  s += "</table>\n<p class=\"note\">Success rates in percent; the best mean per row is bold (lowest for NBT). Standard "
       "error = "
       "sample standard deviation / \u221an over the n seeds (none shown for a single seed).</p></section>\n";

  s += "<section id=\"charts\"><h2>Charts</h2>\n";
  for (const auto& suite : suites) {
    s += "<h3>" + escape(suite) + "</h3>\n<div class=\"charts\">\n";
    for (const auto& m : kMetrics) {
      std::vector<svg::Bar> bars;
      double top = 0;
      for (const auto& algo : algos)
        if (const Aggregate* a = find(suite, algo)) {
          double mean = mean_of(*a, m.key), se = se_of(*a, m.key);
          bars.push_back({algo, html::series_color(algo_color[algo]), mean, se,
                          format("%s: %s%% (n=%d)", algo.c_str(), mean_pm(mean, se, a->runs).c_str(), a->runs)});
          top = std::max(top, mean + se);
        }
      s += "<figure class=\"metric-chart\" data-suite=\"" + escape(suite) + "\" data-metric=\"" + m.key + "\">" +
           svg::bar_chart(m.label, bars, std::max(top, 0.05), "percent", 100.0, "%.0f") + "</figure>\n";
    }
    s += "</div>\n";
  }
  s += "<p class=\"note\">Bars: mean over seeds; whiskers: \u00b1 one standard error.</p></section>\n";

  s += "<section id=\"runs\"><h2>Runs</h2>\n<table id=\"compare-runs\"><tr><th>suite</th><th>algorithm</th><th "
       "class=\"num\">seed</th>"
       "<th class=\"num\">FWT</th><th class=\"num\">NBT</th><th class=\"num\">AUC</th><th>folder</th><th></th></tr>\n";
  std::vector<const RunResult*> sorted;
  for (const auto& r : runs) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [&](const RunResult* a, const RunResult* b) {
    if (a->suite != b->suite) return a->suite < b->suite;
    if (a->algo != b->algo) return algo_color[a->algo] < algo_color[b->algo];
    return a->seed < b->seed;
  });
  for (const RunResult* r : sorted)
    s += format(
        "<tr><td>%s</td><td>%s</td><td class=\"num\">%llu</td><td class=\"num\">%s</td><td class=\"num\">%s</td>"
        "<td class=\"num\">%s</td><td><code>%s</code></td><td>%s</td></tr>\n",
        escape(r->suite).c_str(), escape(r->algo).c_str(), static_cast<unsigned long long>(r->seed),
        html::percent(r->fwt).c_str(), html::percent(r->nbt).c_str(), html::percent(r->auc).c_str(),
        escape(r->dir.string()).c_str(), report_link(r->dir, page_dir).c_str());
  s += "</table></section>\n</main>\n<footer>Written by <code>lotus compare</code> (revision " +
       escape(git_revision()) + "). Self-contained: no scripts, no external files.</footer>\n" + html::page_end();
  return s;
}

fs::path write_compare_page(const fs::path& out_dir, const std::vector<Aggregate>& rows,
                            const std::vector<RunResult>& runs) {
  fs::path p = out_dir / "compare.html";
  files::write_text_atomic(p, render_compare_page(rows, runs, out_dir));
  return p;
}

}  // namespace lotus::eval
