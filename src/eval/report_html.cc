#include "lotus/eval/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::eval::html {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
}

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  auto at = [&](size_t k) { return static_cast<uint32_t>(static_cast<uint8_t>(bytes[k])); };
  for (; i + 3 <= bytes.size(); i += 3) {
    uint32_t v = at(i) << 16 | at(i + 1) << 8 | at(i + 2);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  size_t rest = bytes.size() - i;
  if (rest == 1) {
    uint32_t v = at(i) << 16;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += "==";
  } else if (rest == 2) {
    uint32_t v = at(i) << 16 | at(i + 1) << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += '=';
  }
  return out;
}

std::string base64_decode(std::string_view text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  if (text.size() % 4 != 0) throw Error("base64: length is not a multiple of 4");
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (size_t i = 0; i < text.size(); i += 4) {
    int v[4];
    int pad = 0;
    for (int k = 0; k < 4; ++k) {
      char c = text[i + k];
      if (c == '=' && i + 4 == text.size() && k >= 2) {
        v[k] = 0;
        ++pad;
      } else {
        if (pad) throw Error("base64: data after padding");
        v[k] = value(c);
        if (v[k] < 0) throw Error(strings::format("base64: invalid character at %zu", i + k));
      }
    }
    uint32_t x = static_cast<uint32_t>(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
    out += static_cast<char>(x >> 16 & 255);
    if (pad < 2) out += static_cast<char>(x >> 8 & 255);
    if (pad < 1) out += static_cast<char>(x & 255);
  }
  return out;
}

std::string data_uri(std::string_view mime, std::string_view bytes) {
  return "data:" + std::string(mime) + ";base64," + base64_encode(bytes);
}

std::string percent(double rate) { return strings::format("%.1f", 100.0 * rate); }

std::string exact(double value) { return strings::format("%.17g", value); }

namespace {
struct Rgb {
  double r, g, b;
};
std::string hex(Rgb c) {
  auto q = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))); };
  return strings::format("#%02x%02x%02x", q(c.r), q(c.g), q(c.b));
}
Rgb parse_hex(const std::string& s) {
  if (s.size() != 7 || s[0] != '#') return {255, 255, 255};
  long v = std::strtol(s.c_str() + 1, nullptr, 16);
  return {static_cast<double>(v >> 16 & 255), static_cast<double>(v >> 8 & 255), static_cast<double>(v & 255)};
}
Rgb hsl(double h, double s, double l) {
  auto f = [&](double n) {
    double k = std::fmod(n + h / 30.0, 12.0);
    double a = s * std::min(l, 1 - l);
    return 255 * (l - a * std::max(-1.0, std::min({k - 3, 9 - k, 1.0})));
  };
  return {f(0), f(8), f(4)};
}
// Tableau 10, then its light companions (greys left out: grey means "no skill").
const char* const kSkillPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                                     "#e377c2", "#bcbd22", "#17becf", "#aec7e8", "#ffbb78", "#98df8a",
                                     "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5"};
constexpr int kSkillPaletteSize = sizeof(kSkillPalette) / sizeof(kSkillPalette[0]);
}  // namespace

std::string skill_color(int id) {
  if (id < 0) return "#d9d9d9";
  if (id < kSkillPaletteSize) return kSkillPalette[id];
  // Golden-angle hue steps keep later skills apart; alternate lightness for more contrast.
  int k = id - kSkillPaletteSize;
  return hex(hsl(std::fmod(17.0 + 137.508 * k, 360.0), 0.65, k % 2 ? 0.62 : 0.42));
}

std::string series_color(int index) { return skill_color(index < 0 ? 0 : index); }

std::string rate_color(double rate) {
  // Viridis at 0, 0.25, 0.5, 0.75, 1.
  static const Rgb stops[] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  double t = std::clamp(rate, 0.0, 1.0) * 4;
  int i = std::min(3, static_cast<int>(t));
  double f = t - i;
  const Rgb& a = stops[i];
  const Rgb& b = stops[i + 1];
  return hex({a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)});
}

std::string text_color_on(const std::string& background) {
  Rgb c = parse_hex(background);
  double luma = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
  return luma > 150 ? "#111111" : "#ffffff";
}

std::string page_begin(const std::string& title) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         escape(title) + "</title>\n<style>\n" + R"css(
:root { --fg: #1d2129; --muted: #5f6b7a; --line: #d8dee6; --bg: #ffffff; --panel: #f5f7fa; --ok: #1a9850; --bad: #d73027; }
* { box-sizing: border-box; }
body { margin: 0; font-family: system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
       color: var(--fg); background: var(--bg); font-size: 14px; line-height: 1.45; }
header.top { background: #24313f; color: #fff; padding: 18px 28px 12px; }
header.top h1 { margin: 0 0 4px; font-size: 22px; font-weight: 600; }
header.top .sub { color: #c9d3de; font-size: 13px; }
nav { margin-top: 10px; }
nav a { color: #9fd0ff; margin-right: 16px; text-decoration: none; font-size: 13px; }
main { padding: 8px 28px 40px; max-width: 1400px; }
section { border-bottom: 1px solid var(--line); padding: 10px 0 22px; }
h2 { font-size: 19px; margin: 16px 0 10px; font-weight: 600; }
h3 { font-size: 15px; margin: 16px 0 8px; font-weight: 600; }
h4 { font-size: 14px; margin: 12px 0 6px; font-weight: 600; }
p.note, div.note { color: var(--muted); margin: 6px 0; }
p.missing, div.missing { background: #fff4e5; border-left: 4px solid #f0a030; padding: 6px 10px; margin: 8px 0; }
p.na { background: var(--panel); border-left: 4px solid #8aa0b8; padding: 6px 10px; margin: 8px 0; }
table { border-collapse: collapse; margin: 6px 0 12px; }
th, td { border: 1px solid var(--line); padding: 4px 8px; text-align: left; vertical-align: top; }
th { background: var(--panel); font-weight: 600; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; }
table.kv th { width: 180px; }
code, pre { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 12px; }
pre { background: var(--panel); padding: 10px; overflow: auto; max-height: 480px; border: 1px solid var(--line); }
details > summary { cursor: pointer; color: #2a5d9f; margin: 6px 0; }
.cards { display: flex; gap: 14px; flex-wrap: wrap; margin: 8px 0 14px; }
.card { background: var(--panel); border: 1px solid var(--line); border-radius: 6px; padding: 10px 16px; min-width: 150px; }
.card .label { color: var(--muted); font-size: 12px; }
.card .value { font-size: 26px; font-weight: 600; font-variant-numeric: tabular-nums; }
.card .hint { color: var(--muted); font-size: 11px; }
.charts { display: flex; gap: 24px; flex-wrap: wrap; align-items: flex-start; }
figure { margin: 6px 0; max-width: 100%; overflow-x: auto; }
figcaption { color: var(--muted); font-size: 12px; max-width: 560px; }
table.kv td code { word-break: break-all; }
table.kv { max-width: 720px; }
.chip { display: inline-block; min-width: 22px; padding: 0 5px; border-radius: 4px; font-size: 11px; font-weight: 600;
        text-align: center; margin: 1px 2px; line-height: 18px; }
.legend { margin: 4px 0 8px; }
.timeline { margin: 6px 0 12px; }
.timeline .label { font-size: 12px; color: var(--muted); }
.stage-groups { display: flex; gap: 28px; flex-wrap: wrap; align-items: flex-start; }
.stage-group h4 { margin-top: 4px; }
.episodes { display: flex; gap: 14px; flex-wrap: wrap; }
.episode { border: 3px solid var(--line); border-radius: 6px; padding: 6px; background: #fff; }
.episode.success { border-color: var(--ok); }
.episode.failure { border-color: var(--bad); }
.episode img { display: block; image-rendering: auto; }
.episode .outcome { font-weight: 600; font-size: 12px; margin-top: 4px; }
.episode.success .outcome { color: var(--ok); }
.episode.failure .outcome { color: var(--bad); }
.episode .meta { color: var(--muted); font-size: 11px; }
.bar { display: inline-block; height: 12px; background: #4c78a8; vertical-align: middle; }
.task-block { margin: 10px 0 18px; padding-left: 10px; border-left: 3px solid var(--line); }
.best { font-weight: 700; }
footer { color: var(--muted); font-size: 12px; padding: 12px 28px 30px; }
)css" + "</style>\n</head>\n<body>\n";
}

std::string page_end() { return "</body>\n</html>\n"; }

std::string skill_chip(int id, const std::string& tooltip) {
  std::string bg = skill_color(id);
  std::string label = id < 0 ? "none" : std::to_string(id);
  return "<span class=\"chip\" style=\"background:" + bg + ";color:" + text_color_on(bg) + "\"" +
         (tooltip.empty() ? "" : " title=\"" + escape(tooltip) + "\"") + ">" + label + "</span>";
}

}  // namespace lotus::eval::html
