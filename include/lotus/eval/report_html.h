// Building blocks of the self-contained HTML pages (report.html, compare.html): escaping, base64
// data URIs, number formatting and the colours shared by every chart.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace lotus::eval::html {

// Escapes & < > " ' for text and attribute values.
std::string escape(std::string_view text);

// RFC 4648 base64 (with padding) and its inverse; decode throws lotus::Error on bad input.
std::string base64_encode(std::string_view bytes);
std::string base64_decode(std::string_view text);

// "data:<mime>;base64,<...>".
std::string data_uri(std::string_view mime, std::string_view bytes);

// A rate in [0, 1] as a percentage with one decimal ("85.0").
std::string percent(double rate);
// A number for a data-value attribute: enough digits to read back the double ("%.17g").
std::string exact(double value);

// Colour of skill `id` ("#rrggbb"): a fixed categorical palette (Tableau 20 order), then evenly
// spread hues; -1 (no skill) is light grey.
std::string skill_color(int id);
// Colour of a success rate in [0, 1] (viridis ramp) and a readable text colour on top of it.
std::string rate_color(double rate);
std::string text_color_on(const std::string& background);
// A distinct colour per series index (tasks in curves, algorithms in bar charts).
std::string series_color(int index);

// The page skeleton: <!DOCTYPE html>, <head> with the inline stylesheet, and <body>.
std::string page_begin(const std::string& title);
std::string page_end();

// A small coloured label for skill `id` (its colour, its number).
std::string skill_chip(int id, const std::string& tooltip = "");

}  // namespace lotus::eval::html
