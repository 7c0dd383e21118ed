#include "lotus/eval/report_svg.h"

#include <algorithm>
#include <cmath>

#include "lotus/core/strings.h"
#include "lotus/eval/report_html.h"

namespace lotus::eval::svg {

namespace {
using html::escape;
using strings::format;

std::string open_svg(int width, int height, const std::string& cls) {
  return format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"%s\" width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\" "
      "font-size=\"11\">",
      cls.c_str(), width, height, width, height);
}

std::string shorten(const std::string& s, size_t n) { return s.size() <= n ? s : s.substr(0, n - 1) + "\u2026"; }
}  // namespace

std::string heatmap(const std::vector<std::string>& row_labels, const std::vector<std::string>& col_labels,
                    const std::vector<std::vector<std::optional<double>>>& values, const std::vector<int>& outline_row,
                    const std::string& caption_id) {
  const int cw = 48, ch = 30, left = 120;
  size_t longest = 0;
  for (const auto& c : col_labels) longest = std::max(longest, std::min<size_t>(c.size(), 30));
  const int top = 16 + static_cast<int>(longest * 6.2 * 0.71);
  const int cols = static_cast<int>(col_labels.size()), rows = static_cast<int>(row_labels.size());
  const int legend = 70;
  // Rotated column labels run up and to the right of their column.
  const int label_right = left + cols * cw - cw / 2 + static_cast<int>(longest * 6.2 * 0.71) + 12;
  const int width = std::max(left + cols * cw + legend, label_right), height = top + rows * ch + 28;
  std::string id = caption_id.empty() ? "heat" : caption_id;
  std::string s = open_svg(width, height, "heatmap");
  s += "<defs><linearGradient id=\"" + id + "-ramp\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int k = 0; k <= 4; ++k)
    s += format("<stop offset=\"%d%%\" stop-color=\"%s\"/>", 25 * k, html::rate_color(k / 4.0).c_str());
  s += "</linearGradient></defs>";
  for (int j = 0; j < cols; ++j) {
    double x = left + j * cw + cw / 2.0, y = top - 6;
    s += format("<text x=\"%.1f\" y=\"%.1f\" transform=\"rotate(-45 %.1f %.1f)\"><title>%s</title>%s</text>", x, y, x,
                y, escape(col_labels[j]).c_str(), escape(shorten(col_labels[j], 30)).c_str());
  }
  for (int r = 0; r < rows; ++r) {
    s += format("<text x=\"%d\" y=\"%d\" text-anchor=\"end\">%s</text>", left - 8, top + r * ch + ch / 2 + 4,
                escape(row_labels[r]).c_str());
    for (int j = 0; j < cols; ++j) {
      int x = left + j * cw, y = top + r * ch;
      const auto& v = (r < static_cast<int>(values.size()) && j < static_cast<int>(values[r].size()))
                          ? values[r][j]
                          : std::optional<double>();
      if (v) {
        std::string bg = html::rate_color(*v);
        s += format(
            "<g class=\"cell\" data-row=\"%d\" data-col=\"%d\" data-value=\"%s\"><title>%s after %s: %s%%</title>"
            "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"%s\" stroke=\"#ffffff\"/>"
            "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\" fill=\"%s\">%s</text></g>",
            r, j, html::exact(*v).c_str(), escape(col_labels[j]).c_str(), escape(row_labels[r]).c_str(),
            html::percent(*v).c_str(), x, y, cw, ch, bg.c_str(), x + cw / 2, y + ch / 2 + 4,
            html::text_color_on(bg).c_str(), html::percent(*v).c_str());
      } else {
        s += format(
            "<g class=\"cell empty\" data-row=\"%d\" data-col=\"%d\"><title>not learned yet</title>"
            "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#eef1f4\" stroke=\"#ffffff\"/>"
            "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\" fill=\"#a0a8b2\">\u2013</text></g>",
            r, j, x, y, cw, ch, x + cw / 2, y + ch / 2 + 4);
      }
    }
  }
  for (int j = 0; j < cols && j < static_cast<int>(outline_row.size()); ++j)
    if (outline_row[j] >= 0 && outline_row[j] < rows)
      s += format(
          "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#111111\" stroke-width=\"2\"/>",
          left + j * cw + 1, top + outline_row[j] * ch + 1, cw - 2, ch - 2);
  // Colour ramp legend.
  int lx = left + cols * cw + 18, ly = top, lh = std::max(60, rows * ch);
  s += format("<rect x=\"%d\" y=\"%d\" width=\"12\" height=\"%d\" fill=\"url(#%s-ramp)\"/>", lx, ly, lh, id.c_str());
  s += format("<text x=\"%d\" y=\"%d\">100%%</text><text x=\"%d\" y=\"%d\">0%%</text>", lx + 16, ly + 9, lx + 16,
              ly + lh);
  return s + "</svg>";
}

std::string line_chart(const std::vector<Series>& series, const Axis& x, const Axis& y, int width, int height) {
  const int ml = 52, mr = 190, mt = 14, mb = 42;
  height = std::max(height, mt + 16 * static_cast<int>(series.size()) + mb);
  const int pw = width - ml - mr, ph = height - mt - mb;
  auto px = [&](double v) { return x.hi > x.lo ? ml + (v - x.lo) / (x.hi - x.lo) * pw : ml + pw / 2.0; };
  auto py = [&](double v) { return y.hi > y.lo ? mt + ph - (v - y.lo) / (y.hi - y.lo) * ph : mt + ph / 2.0; };
  std::string s = open_svg(width, height, "line-chart");
  for (const auto& [v, label] : y.ticks) {
    s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#e3e7ec\"/>", ml, ml + pw, py(v), py(v));
    s += format("<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%s</text>", ml - 6, py(v) + 4, escape(label).c_str());
  }
  for (const auto& [v, label] : x.ticks)
    s += format("<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>", px(v), mt + ph + 16,
                escape(label).c_str());
  s += format("<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"#9aa5b1\"/>", ml, mt, pw, ph);
  s += format("<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>", ml + pw / 2, height - 6,
              escape(x.label).c_str());
  s += format("<text x=\"12\" y=\"%d\" text-anchor=\"middle\" transform=\"rotate(-90 12 %d)\">%s</text>", mt + ph / 2,
              mt + ph / 2, escape(y.label).c_str());
  for (size_t i = 0; i < series.size(); ++i) {
    const Series& se = series[i];
    s += "<g class=\"series\"><title>" + escape(se.name) + "</title>";
    if (se.points.size() > 1) {
      std::string pts;
      for (const auto& [a, b] : se.points) pts += format("%.1f,%.1f ", px(a), py(b));
      s += "<polyline fill=\"none\" stroke=\"" + se.color + "\" stroke-width=\"2\" points=\"" + pts + "\"/>";
    }
    for (const auto& [a, b] : se.points)
      s += format("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" fill=\"%s\"><title>%s: (%s, %s)</title></circle>", px(a),
                  py(b), se.color.c_str(), escape(se.name).c_str(), html::exact(a).c_str(), html::exact(b).c_str());
    s += "</g>";
    int ly = mt + 8 + 16 * static_cast<int>(i);
    s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"3\"/>", ml + pw + 12,
                ml + pw + 30, ly, ly, se.color.c_str());
    s += format("<text x=\"%d\" y=\"%d\"><title>%s</title>%s</text>", ml + pw + 36, ly + 4, escape(se.name).c_str(),
                escape(shorten(se.name, 26)).c_str());
  }
  return s + "</svg>";
}

std::string bar_chart(const std::string& title, const std::vector<Bar>& bars, double y_max, const std::string& y_label,
                      double value_scale, const char* value_format, int width, int height) {
  const int ml = 46, mr = 10, mt = 26, mb = 74;
  const int pw = width - ml - mr, ph = height - mt - mb;
  if (!(y_max > 0)) y_max = 1;
  // Round the axis up to a multiple of a 1/2/2.5/5 x 10^k step (in displayed units).
  const double shown = y_max * value_scale;
  double step = std::pow(10.0, std::floor(std::log10(shown / 4)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (shown / (m * step) <= 5.0 + 1e-9) {
      step *= m;
      break;
    }
  const int ticks = static_cast<int>(std::ceil(shown / step - 1e-9));
  y_max = ticks * step / value_scale;
  auto py = [&](double v) { return mt + ph - std::clamp(v / y_max, 0.0, 1.0) * ph; };
  std::string s = open_svg(width, height, "bar-chart");
  s += format("<text x=\"%d\" y=\"16\" font-size=\"13\" font-weight=\"600\">%s</text>", ml, escape(title).c_str());
  for (int k = 0; k <= ticks; ++k) {
    double v = k * step / value_scale;
    s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#e3e7ec\"/>", ml, ml + pw, py(v), py(v));
    s += format("<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">", ml - 5, py(v) + 4) +
         format(value_format, v * value_scale) + "</text>";
  }
  s += format("<text x=\"11\" y=\"%d\" text-anchor=\"middle\" transform=\"rotate(-90 11 %d)\">%s</text>", mt + ph / 2,
              mt + ph / 2, escape(y_label).c_str());
  const int n = std::max<int>(1, static_cast<int>(bars.size()));
  const double slot = static_cast<double>(pw) / n, bw = std::min(48.0, slot * 0.66);
  for (size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    double cx = ml + slot * (i + 0.5);
    s += format("<g class=\"bar\" data-label=\"%s\" data-value=\"%s\" data-error=\"%s\"><title>%s</title>",
                escape(b.label).c_str(), html::exact(b.value).c_str(), html::exact(b.error).c_str(),
                escape(b.title.empty() ? b.label : b.title).c_str());
    s += format("<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"/>", cx - bw / 2, py(b.value),
                bw, mt + ph - py(b.value), b.color.c_str());
    double top = b.value;
    if (b.error > 0) {
      double lo = py(b.value - b.error), hi = py(b.value + b.error);
      s += format(
          "<line class=\"whisker\" x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#222\" "
          "stroke-width=\"1.5\"/>",
          cx, cx, lo, hi);
      s += format("<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#222\" stroke-width=\"1.5\"/>",
                  cx - 6, cx + 6, lo, lo);
      s += format("<line x1=\"%.1f\" x2=\"%.1f\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#222\" stroke-width=\"1.5\"/>",
                  cx - 6, cx + 6, hi, hi);
      top = b.value + b.error;
    }
    s += format("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">", cx, py(top) - 4) +
         format(value_format, b.value * value_scale) + "</text></g>";
    double ly = mt + ph + 12;
    s += format("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" transform=\"rotate(-35 %.1f %.1f)\">%s</text>", cx + 4,
                ly, cx + 4, ly, escape(shorten(b.label, 18)).c_str());
  }
  s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%d\" y2=\"%d\" stroke=\"#9aa5b1\"/>", ml, ml + pw, mt + ph, mt + ph);
  return s + "</svg>";
}

std::string stacked_bars(const std::vector<std::string>& categories, const std::vector<std::vector<double>>& stacks,
                         const std::vector<std::string>& part_names, const std::vector<std::string>& part_colors,
                         const std::string& y_label, int width, int height) {
  const int ml = 40, mr = 150, mt = 12, mb = 36;
  const int pw = width - ml - mr, ph = height - mt - mb;
  double y_max = 1;
  for (const auto& st : stacks) {
    double t = 0;
    for (double v : st) t += v;
    y_max = std::max(y_max, t);
  }
  y_max = std::ceil(y_max);
  auto py = [&](double v) { return mt + ph - v / y_max * ph; };
  std::string s = open_svg(width, height, "stacked-bars");
  int step = std::max(1, static_cast<int>(std::ceil(y_max / 5)));
  for (int v = 0; v <= y_max; v += step) {
    s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%.1f\" y2=\"%.1f\" stroke=\"#e3e7ec\"/>", ml, ml + pw, py(v), py(v));
    s += format("<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%d</text>", ml - 5, py(v) + 4, v);
  }
  s += format("<text x=\"10\" y=\"%d\" text-anchor=\"middle\" transform=\"rotate(-90 10 %d)\">%s</text>", mt + ph / 2,
              mt + ph / 2, escape(y_label).c_str());
  const int n = std::max<int>(1, static_cast<int>(categories.size()));
  const double slot = static_cast<double>(pw) / n, bw = std::min(40.0, slot * 0.6);
  for (size_t c = 0; c < categories.size(); ++c) {
    double cx = ml + slot * (c + 0.5), base = 0;
    for (size_t p = 0; p < part_names.size() && c < stacks.size() && p < stacks[c].size(); ++p) {
      double v = stacks[c][p];
      if (v <= 0) continue;
      s += format(
          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"><title>%s: %s %g</title></rect>",
          cx - bw / 2, py(base + v), bw, py(base) - py(base + v), part_colors[p].c_str(), escape(categories[c]).c_str(),
          escape(part_names[p]).c_str(), v);
      base += v;
    }
    s += format("<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>", cx, py(base) - 4, base);
    s += format("<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>", cx, mt + ph + 16,
                escape(categories[c]).c_str());
  }
  s += format("<line x1=\"%d\" x2=\"%d\" y1=\"%d\" y2=\"%d\" stroke=\"#9aa5b1\"/>", ml, ml + pw, mt + ph, mt + ph);
  for (size_t p = 0; p < part_names.size(); ++p) {
    int ly = mt + 10 + 18 * static_cast<int>(p);
    s += format("<rect x=\"%d\" y=\"%d\" width=\"12\" height=\"12\" fill=\"%s\"/><text x=\"%d\" y=\"%d\">%s</text>",
                ml + pw + 14, ly - 9, part_colors[p].c_str(), ml + pw + 32, ly + 1, escape(part_names[p]).c_str());
  }
  return s + "</svg>";
}

std::string scatter(const std::vector<Point>& points, const std::string& x_label, const std::string& y_label, int width,
                    int height) {
  const int m = 30;
  const int pw = width - 2 * m, ph = height - 2 * m;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (!points.empty()) {
    x0 = x1 = points[0].x;
    y0 = y1 = points[0].y;
    for (const auto& p : points) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
  }
  double rx = std::max(x1 - x0, 1e-12), ry = std::max(y1 - y0, 1e-12);
  double scale = 0.94 * std::min(pw / rx, ph / ry);  // a margin so edge points are not clipped
  double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  std::string s = open_svg(width, height, "scatter");
  s += format("<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"#fbfcfd\" stroke=\"#9aa5b1\"/>", m / 2, m / 2,
              width - m, height - m);
  s += format("<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>", width / 2, height - 4,
              escape(x_label).c_str());
  s += format("<text x=\"10\" y=\"%d\" text-anchor=\"middle\" transform=\"rotate(-90 10 %d)\">%s</text>", height / 2,
              height / 2, escape(y_label).c_str());
  for (const auto& p : points) {
    double sx = width / 2.0 + (p.x - cx) * scale, sy = height / 2.0 - (p.y - cy) * scale;
    if (p.hollow)
      s += format("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.6\" fill=\"#ffffff\" stroke=\"%s\" stroke-width=\"1.8\">", sx,
                  sy, p.color.c_str());
    else
      s += format("<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.8\" fill=\"%s\" fill-opacity=\"0.85\">", sx, sy,
                  p.color.c_str());
    s += "<title>" + escape(p.title) + "</title></circle>";
  }
  return s + "</svg>";
}

std::vector<Span> runs_of(const std::vector<int>& per_step) {
  std::vector<Span> out;
  for (int t = 0; t < static_cast<int>(per_step.size()); ++t) {
    if (out.empty() || out.back().skill != per_step[t])
      out.push_back({t, t + 1, per_step[t]});
    else
      out.back().end = t + 1;
  }
  return out;
}

std::string timeline(const std::vector<Span>& spans, int length, const std::vector<Keyframe>& keyframes, int width,
                     int thumb, const std::string& unit) {
  const int ml = 8, mr = 8, bar_h = 16;
  const int pw = width - ml - mr;
  const int n = static_cast<int>(keyframes.size());
  const int gap = 4;
  int tw = n ? std::min(thumb, (pw - gap * (n - 1)) / n) : 0;
  tw = std::max(tw, 8);
  const int top = n ? tw + 22 : 4;
  const int height = top + bar_h + 18;
  auto px = [&](double f) { return ml + (length > 0 ? f / length : 0.0) * pw; };
  std::string s = open_svg(width, height, "timeline");
  if (n) {
    // Thumbnails as close to their frame as possible, left to right without overlap.
    std::vector<double> x(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      double want = px(keyframes[i].frame) - tw / 2.0;
      x[i] = std::max(want, i ? x[i - 1] + tw + gap : static_cast<double>(ml));
    }
    for (int i = n - 1; i >= 0; --i)
      x[i] = std::min(x[i], i == n - 1 ? static_cast<double>(ml + pw - tw) : x[i + 1] - tw - gap);
    for (int i = 0; i < n; ++i) {
      double fx = px(keyframes[i].frame);
      s += format("<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"#7b8794\" stroke-width=\"1\"/>",
                  x[i] + tw / 2.0, tw + 2, fx, top);
      s += format(
          "<image class=\"keyframe\" x=\"%.1f\" y=\"0\" width=\"%d\" height=\"%d\" href=\"%s\"><title>%s "
          "%d</title></image>",
          x[i], tw, tw, keyframes[i].image_uri.c_str(), escape(unit).c_str(), keyframes[i].frame);
    }
  }
  for (const auto& sp : spans) {
    double a = px(sp.start), b = px(sp.end);
    std::string who = sp.skill < 0 ? std::string("no skill") : "skill " + std::to_string(sp.skill);
    s += format(
        "<rect class=\"span\" data-skill=\"%d\" x=\"%.2f\" y=\"%d\" width=\"%.2f\" height=\"%d\" fill=\"%s\">"
        "<title>%ss %d\u2013%d: %s</title></rect>",
        sp.skill, a, top, std::max(b - a, 0.5), bar_h, html::skill_color(sp.skill).c_str(), escape(unit).c_str(),
        sp.start, sp.end - 1, escape(who).c_str());
    if (b - a >= 18 && sp.skill >= 0)
      s += format("<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\" fill=\"%s\" pointer-events=\"none\">%d</text>",
                  (a + b) / 2, top + 12, html::text_color_on(html::skill_color(sp.skill)).c_str(), sp.skill);
  }
  s += format("<text x=\"%d\" y=\"%d\" fill=\"#5f6b7a\">0</text>", ml, top + bar_h + 13);
  s += format("<text x=\"%d\" y=\"%d\" text-anchor=\"end\" fill=\"#5f6b7a\">%d %ss</text>", ml + pw, top + bar_h + 13,
              length, escape(unit).c_str());
  return s + "</svg>";
}

}  // namespace lotus::eval::svg
