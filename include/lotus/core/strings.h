// Small string helpers shared by the config loader, tables and error messages.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace lotus::strings {

// Edit distance with adjacent transpositions (for "did you mean" suggestions).
size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word` by edit distance; empty when none is within a useful distance.
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

std::vector<std::string> split(std::string_view s, char sep);
std::string join(const std::vector<std::string>& parts, std::string_view sep);
std::string trim(std::string_view s);
bool starts_with(std::string_view s, std::string_view prefix);
bool ends_with(std::string_view s, std::string_view suffix);

// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// "12.3 s", "4 min 05 s", "1 h 02 min".
std::string human_duration(double seconds);

// A plain-text table with a header row; columns are left-aligned, numbers right-aligned.
class Table {
 public:
  explicit Table(std::vector<std::string> header);
  void add_row(std::vector<std::string> row);
  std::string str() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace lotus::strings
