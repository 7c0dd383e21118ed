// The run report: one self-contained HTML page per run folder (docs/run-folder.md), and one page
// across runs for `lotus compare`. Everything is inline (CSS in <style>, charts as <svg>, images
// as base64 data URIs; no script, no fonts, no network), so the file opens from disk anywhere.
//
//   eval::write_report(run_dir, cfg.report);   // <run_dir>/report.html, at the end of `lotus run`
//
// Sections: run summary (suite, algorithm, seed, git revision, wall time per phase, tasks, the
// resolved config), results (success matrix heatmap, success-over-stages curves, FWT/NBT/AUC),
// skill library (skills per stage, new skills, per-demo skill timelines with keyframes, a PCA map
// of segment features), rollouts (recorded episodes with outcome and the chosen skill over time).
// A missing optional file makes its section say what is missing; sections that do not apply
// (a flat baseline has no skill library) say so.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "lotus/eval/compare.h"
#include "lotus/eval/eval_config.h"

namespace lotus::eval {

struct ReportResult {
  std::filesystem::path path;      // the page written
  size_t bytes = 0;                // its size
  std::vector<std::string> notes;  // what was missing or skipped (also shown in the page)
};

// The report of a run folder as HTML text. A lotus::Error when `run_dir` is not a folder, is not a
// run folder, or lacks a readable results.json (the error names the folder or file).
std::string render_report(const std::filesystem::path& run_dir, const ReportConfig& cfg,
                          std::vector<std::string>* notes = nullptr);

// Writes the report atomically to `out` (default <run_dir>/report.html).
ReportResult write_report(const std::filesystem::path& run_dir, const ReportConfig& cfg,
                          const std::filesystem::path& out = {});

// The comparison page: the paper's Table 1 (mean +- standard error over seeds per suite and
// algorithm), bar charts with standard-error whiskers per metric, and the runs with links to their
// reports (relative to `page_dir`, the folder the page is written to).
std::string render_compare_page(const std::vector<Aggregate>& rows, const std::vector<RunResult>& runs,
                                const std::filesystem::path& page_dir);
// Writes <out_dir>/compare.html atomically; returns its path.
std::filesystem::path write_compare_page(const std::filesystem::path& out_dir, const std::vector<Aggregate>& rows,
                                         const std::vector<RunResult>& runs);

}  // namespace lotus::eval
