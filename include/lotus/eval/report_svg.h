// Inline SVG charts of the report pages, written as text (no plotting library, no script): the
// success-matrix heatmap, line charts, bar charts with error whiskers, stacked bars, a scatter map
// and skill timelines. Every chart is a complete <svg> element; labels are escaped here.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace lotus::eval::svg {

// Rows x columns of values in [0, 1] (unset = not applicable, drawn grey). The cell of column j
// in row outline_row[j] is outlined (the task's own stage). Cells carry data-row, data-col and
// data-value attributes with the exact value.
std::string heatmap(const std::vector<std::string>& row_labels, const std::vector<std::string>& col_labels,
                    const std::vector<std::vector<std::optional<double>>>& values, const std::vector<int>& outline_row,
                    const std::string& caption_id = "");

struct Series {
  std::string name, color;
  std::vector<std::pair<double, double>> points;  // (x, y), drawn in order
};
struct Axis {
  std::string label;
  double lo = 0, hi = 1;
  std::vector<std::pair<double, std::string>> ticks;  // value, label
};
// Lines with markers and a legend on the right.
std::string line_chart(const std::vector<Series>& series, const Axis& x, const Axis& y, int width = 560,
                       int height = 300);

struct Bar {
  std::string label, color;
  double value = 0, error = 0;  // whisker: value +- error (not drawn when 0)
  std::string title;            // tooltip
};
// Vertical bars from 0 with whiskers; y from 0 to at least y_max, rounded up to a round tick step
// (values and ticks are drawn with `value_format`, a printf format applied to value * value_scale).
std::string bar_chart(const std::string& title, const std::vector<Bar>& bars, double y_max, const std::string& y_label,
                      double value_scale = 1.0, const char* value_format = "%.1f", int width = 320, int height = 240);

// One stacked bar per category: stacks[c][s] is the height of part s of category c.
std::string stacked_bars(const std::vector<std::string>& categories, const std::vector<std::vector<double>>& stacks,
                         const std::vector<std::string>& part_names, const std::vector<std::string>& part_colors,
                         const std::string& y_label, int width = 420, int height = 220);

struct Point {
  double x = 0, y = 0;
  std::string color, title;
  bool hollow = false;  // drawn as a ring (e.g. segments of tasks from later stages)
};
// A scatter plot scaled to the points' bounding box (equal scale on both axes).
std::string scatter(const std::vector<Point>& points, const std::string& x_label, const std::string& y_label,
                    int width = 640, int height = 460);

struct Span {
  int start = 0, end = 0;  // [start, end) in steps/frames
  int skill = -1;
};
// Run-length spans of a per-step skill sequence (skill -1 kept as its own span).
std::vector<Span> runs_of(const std::vector<int>& per_step);

struct Keyframe {
  int frame = 0;
  std::string image_uri;  // data URI of the thumbnail
};
// A horizontal bar of coloured spans over [0, length); above it, thumbnails (thumb x thumb)
// connected by a line to the frame they show. Without keyframes only the bar is drawn.
std::string timeline(const std::vector<Span>& spans, int length, const std::vector<Keyframe>& keyframes, int width,
                     int thumb, const std::string& unit = "frame");

}  // namespace lotus::eval::svg
