#include "lotus/core/config.h"

#include "lotus/core/files.h"
#include "lotus/core/json_text.h"
#include "lotus/core/strings.h"

namespace lotus::config {
namespace detail {

std::string join_path(const std::string& root, const std::string& key) { return root.empty() ? key : root + "." + key; }

std::string type_name_of(const Json& j) {
  switch (j.type()) {
    case Json::value_t::boolean:
      return "bool";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return "int";
    case Json::value_t::number_float:
      return "float";
    case Json::value_t::string:
      return "string";
    case Json::value_t::array:
      return "list";
    case Json::value_t::object:
      return "object";
    default:
      return "null";
  }
}

void fail_type(const std::string& path, const char* expected, const Json& got) {
  throw ConfigError("config: " + path + ": expected " + expected + ", got " + type_name_of(got) + " " + got.dump());
}

void fail_int_range(const std::string& path, const Json& got, long long lo, unsigned long long hi) {
  throw ConfigError("config: " + path + " = " + got.dump() + " is out of range; allowed range is [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

void fail_range(const std::string& path, const Json& value, const Json& lo, const Json& hi) {
  throw ConfigError("config: " + path + " = " + value.dump() + " is out of range; allowed range is [" + lo.dump() +
                    ", " + hi.dump() + "]");
}

void fail_choice(const std::string& path, const std::string& value, const Choices& c) {
  std::string msg =
      "config: " + path + " = \"" + value + "\" is not allowed; choose one of: " + strings::join(c.values, ", ");
  std::string near = strings::closest(value, c.values);
  if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
  throw ConfigError(msg);
}

void check_unknown(const Json& j, const std::string& path, const std::vector<std::string>& known) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const auto& k : known) ok = ok || k == it.key();
    if (ok) continue;
    std::string msg = "config: unknown key '" + join_path(path, it.key()) + "'";
    std::string near = strings::closest(it.key(), known);
    if (!near.empty())
      msg += "; did you mean '" + join_path(path, near) + "'?";
    else
      msg += "; valid keys here: " + strings::join(known, ", ");
    throw ConfigError(msg);
  }
}

}  // namespace detail

void merge_patch(Json& base, const Json& patch) {
  if (!patch.is_object() || !base.is_object()) {
    base = patch;
    return;
  }
  for (auto it = patch.begin(); it != patch.end(); ++it) {
    auto b = base.find(it.key());
    if (b != base.end() && b->is_object() && it->is_object())
      merge_patch(*b, *it);
    else
      base[it.key()] = *it;
  }
}

namespace {
// Configs nest a few levels; JSON nested tens of thousands deep overflowed the stack when an error
// message printed it. Checked on the text, before parsing (outside strings).
constexpr int kMaxNesting = 64;
void check_nesting(const std::string& text, const std::string& source) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!in_string && c == '/' && i + 1 < text.size() && (text[i + 1] == '/' || text[i + 1] == '*')) {
      // Comments (presets have them): skip to their end.
      const bool line = text[i + 1] == '/';
      const size_t end = line ? text.find('\n', i) : text.find("*/", i + 2);
      if (end == std::string::npos) break;
      i = line ? end : end + 1;
      continue;
    }
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        throw ConfigError(source + ": nested more than " + std::to_string(kMaxNesting) + " levels deep");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}
}  // namespace

Json parse_assignment(const std::string& assignment) {
  size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set '" + assignment + "': expected key.path=value, e.g. --set train.epochs=5");
  std::string key = strings::trim(assignment.substr(0, eq));
  std::string text = assignment.substr(eq + 1);
  check_nesting(text, "--set " + key);
  Json value;
  try {
    value = Json::parse(text);
  } catch (const Json::parse_error&) {
    value = text;                       // a bare word: a string
  } catch (const Json::exception& e) {  // e.g. 1e400: a number out of range
    throw ConfigError("--set " + key + ": " + std::string(e.what()));
  }
  auto parts = strings::split(key, '.');
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError("--set '" + assignment + "': empty component in key '" + key + "'");
  Json out = value;
  for (size_t i = parts.size(); i-- > 0;) {
    Json o = Json::object();
    o[parts[i]] = std::move(out);
    out = std::move(o);
  }
  return out;
}

Json parse_text(const std::string& text, const std::string& source) {
  check_nesting(text, source);
  try {
    return Json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const Json::parse_error& e) {
    throw ConfigError(source + ": not valid JSON (" + std::string(e.what()) + ")");
  } catch (const Json::exception& e) {  // e.g. 1e400: a number out of range
    throw ConfigError(source + ": " + std::string(e.what()));
  }
}

Json read_json_file(const std::string& path) { return parse_text(files::read_text(path), path); }

Json parse_text_or_discarded(const std::string& text) {
  try {
    check_nesting(text, "");
  } catch (const ConfigError&) {
    return Json(Json::value_t::discarded);
  }
  return Json::parse(text, nullptr, /*allow_exceptions=*/false);
}

}  // namespace lotus::config
