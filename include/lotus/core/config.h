// Strict configuration (after robomimic's locked configs). A config struct derives from Section
// and lists its fields once, in visit():
//
//   struct GmmConfig : config::Section {
//     int modes = 5;                       // mixture components
//     template <class V> void visit(V& v) { v("modes", modes, "mixture components", 1, 64); }
//   };
//
// The same visit() drives loading from JSON (unknown keys are errors naming the full path and the
// closest valid key; values are type- and range-checked), dumping the resolved config, and the
// `lotus config --doc` listing.
#pragma once

#include <cmath>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lotus/core/error.h"

namespace lotus::config {

using Json = nlohmann::ordered_json;

// Base of every config struct.
struct Section {};

// The allowed values of a string field.
struct Choices {
  std::vector<std::string> values;
  Choices(std::initializer_list<std::string> v) : values(v) {}
  explicit Choices(std::vector<std::string> v) : values(std::move(v)) {}
};

// A string choice held as an enum: files and dumps hold the name, code holds the value, parsed
// once when the config is loaded.
//
//   enum class Modality { rgb, state };
//   inline const config::Names<Modality> kModalities{{"rgb", Modality::rgb}, {"state", Modality::state}};
//   v("modality", modality, "observation input", kModalities);
template <class E>
struct Names {
  std::vector<std::pair<std::string, E>> values;
  Names(std::initializer_list<std::pair<std::string, E>> v) : values(v) {}
  // The name of a value (every value a field can hold is listed).
  const std::string& name(E e) const {
    for (const auto& [n, v] : values)
      if (v == e) return n;
    throw Error("config: an enum value without a name");
  }
  // The value of a name; false when it is none of them.
  bool find(const std::string& n, E& out) const {
    for (const auto& [k, v] : values)
      if (k == n) {
        out = v;
        return true;
      }
    return false;
  }
  Choices choices() const {
    std::vector<std::string> c;
    for (const auto& [n, v] : values) c.push_back(n);
    return Choices(std::move(c));
  }
};

namespace detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
constexpr bool is_section = std::is_base_of_v<Section, T>;
template <class T>
constexpr bool is_int = std::is_integral_v<T> && !std::is_same_v<T, bool>;

std::string join_path(const std::string& root, const std::string& key);
std::string type_name_of(const Json& j);
[[noreturn]] void fail_type(const std::string& path, const char* expected, const Json& got);
[[noreturn]] void fail_int_range(const std::string& path, const Json& got, long long lo, unsigned long long hi);
[[noreturn]] void fail_range(const std::string& path, const Json& value, const Json& lo, const Json& hi);
[[noreturn]] void fail_choice(const std::string& path, const std::string& value, const Choices& c);
void check_unknown(const Json& j, const std::string& path, const std::vector<std::string>& known);
}  // namespace detail

class Loader;
template <class T>
void load_value(const Json& j, const std::string& path, T& out);

// Reads fields from a JSON object; keys absent from the JSON keep their defaults.
class Loader {
 public:
  Loader(const Json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_null() && !j_.is_object()) detail::fail_type(path_.empty() ? "config" : path_, "an object", j_);
  }
  template <class T>
  void operator()(const char* key, T& v, const char* /*doc*/) {
    if (const Json* e = find(key)) load_value(*e, detail::join_path(path_, key), v);
  }
  template <class T, class L>
  void operator()(const char* key, T& v, const char* doc, L lo, L hi) {
    (*this)(key, v, doc);
    check_range(detail::join_path(path_, key), v, lo, hi);
  }
  template <class T>
  void operator()(const char* key, T& v, const char* doc, const Choices& c) {
    (*this)(key, v, doc);
    check_choice(detail::join_path(path_, key), v, c);
  }
  template <class E>
  void operator()(const char* key, E& v, const char*, const Names<E>& names) {
    const Json* e = find(key);
    if (!e) return;
    const std::string path = detail::join_path(path_, key);
    std::string name;
    load_value(*e, path, name);  // a string, or the usual type error
    if (!names.find(name, v)) detail::fail_choice(path, name, names.choices());
  }
  // Unknown keys in this object are errors.
  void finish() const {
    if (j_.is_object()) detail::check_unknown(j_, path_, known_);
  }

 private:
  const Json* find(const char* key) {
    known_.emplace_back(key);
    if (!j_.is_object()) return nullptr;
    auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  template <class T, class L>
  static void check_range(const std::string& path, const T& v, L lo, L hi) {
    if constexpr (detail::is_vector<T>::value) {
      for (size_t i = 0; i < v.size(); ++i) check_range(path + "[" + std::to_string(i) + "]", v[i], lo, hi);
    } else {
      if (!(v >= static_cast<T>(lo) && v <= static_cast<T>(hi))) detail::fail_range(path, Json(v), Json(lo), Json(hi));
    }
  }
  static void check_choice(const std::string& path, const std::string& v, const Choices& c) {
    for (const auto& s : c.values)
      if (s == v) return;
    detail::fail_choice(path, v, c);
  }
  static void check_choice(const std::string& path, const std::vector<std::string>& v, const Choices& c) {
    for (size_t i = 0; i < v.size(); ++i) check_choice(path + "[" + std::to_string(i) + "]", v[i], c);
  }

  const Json& j_;
  std::string path_;
  std::vector<std::string> known_;
};

template <class T>
void load_value(const Json& j, const std::string& path, T& out) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) detail::fail_type(path, "true or false", j);
    out = j.get<bool>();
  } else if constexpr (detail::is_int<T>) {
    // In T's range, or an error: 4294967298 must not become 2, nor 2^64 become 0.
    using L = std::numeric_limits<T>;
    const char* expected = std::is_unsigned_v<T> ? "a non-negative integer" : "an integer";
    if (j.is_number_unsigned()) {
      const auto v = j.get<unsigned long long>();
      if (v > static_cast<unsigned long long>(L::max())) detail::fail_int_range(path, j, L::min(), L::max());
      out = static_cast<T>(v);
    } else if (j.is_number_integer()) {
      const auto v = j.get<long long>();
      if (std::is_unsigned_v<T> && v < 0) detail::fail_type(path, expected, j);
      if (v < static_cast<long long>(L::min()) || (!std::is_unsigned_v<T> && v > static_cast<long long>(L::max())))
        detail::fail_int_range(path, j, L::min(), L::max());
      out = static_cast<T>(v);
    } else if (j.is_number_float() && std::floor(j.get<double>()) == j.get<double>()) {
      const double v = j.get<double>();
      // 2^digits is exactly representable; the largest T is 2^digits - 1.
      if (v < static_cast<double>(L::min()) || v >= std::ldexp(1.0, L::digits))
        detail::fail_int_range(path, j, L::min(), L::max());
      out = static_cast<T>(v);
    } else {
      detail::fail_type(path, expected, j);
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!j.is_number()) detail::fail_type(path, "a number", j);
    out = j.get<T>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!j.is_string()) detail::fail_type(path, "a string", j);
    out = j.get<std::string>();
  } else if constexpr (detail::is_vector<T>::value) {
    if (!j.is_array()) detail::fail_type(path, "a list", j);
    T v(j.size());
    for (size_t i = 0; i < j.size(); ++i) load_value(j[i], path + "[" + std::to_string(i) + "]", v[i]);
    out = std::move(v);
  } else {
    static_assert(detail::is_section<T>, "config fields must be bool, integers, floats, strings, lists or Sections");
    if (!j.is_object()) detail::fail_type(path, "an object", j);
    Loader sub(j, path);
    out.visit(sub);
    sub.finish();
  }
}

// Writes every field (the fully resolved config).
class Dumper {
 public:
  template <class T>
  void operator()(const char* key, T& v, const char* = nullptr) {
    out_[key] = to_json(v);
  }
  template <class T, class L>
  void operator()(const char* key, T& v, const char*, L, L) {
    out_[key] = to_json(v);
  }
  template <class T>
  void operator()(const char* key, T& v, const char*, const Choices&) {
    out_[key] = to_json(v);
  }
  template <class E>
  void operator()(const char* key, E& v, const char*, const Names<E>& names) {
    out_[key] = names.name(v);
  }
  Json& json() { return out_; }

  template <class T>
  static Json to_json(const T& v) {
    if constexpr (detail::is_vector<T>::value) {
      Json a = Json::array();
      for (const auto& e : v) a.push_back(to_json(e));
      return a;
    } else if constexpr (detail::is_section<T>) {
      Dumper d;
      T copy = v;
      copy.visit(d);
      return d.out_;
    } else {
      return Json(v);
    }
  }

 private:
  Json out_ = Json::object();
};

// One documented key, for `lotus config --doc`.
struct FieldDoc {
  std::string path, type, value, allowed, doc;
};

class Describer {
 public:
  explicit Describer(std::string root = "") : root_(std::move(root)) {}
  template <class T>
  void operator()(const char* key, T& v, const char* doc) {
    add(key, v, doc, "");
  }
  template <class T, class L>
  void operator()(const char* key, T& v, const char* doc, L lo, L hi) {
    add(key, v, doc, "[" + Json(lo).dump() + ", " + Json(hi).dump() + "]");
  }
  template <class T>
  void operator()(const char* key, T& v, const char* doc, const Choices& c) {
    add(key, v, doc, allowed(c));
  }
  template <class E>
  void operator()(const char* key, E& v, const char* doc, const Names<E>& names) {
    std::string name = names.name(v);
    add(key, name, doc, allowed(names.choices()));
  }
  std::vector<FieldDoc>& fields() { return fields_; }

 private:
  static std::string allowed(const Choices& c) {
    std::string a;
    for (const auto& s : c.values) a += (a.empty() ? "" : "|") + s;
    return a;
  }
  template <class T>
  void add(const char* key, T& v, const char* doc, std::string allowed) {
    std::string path = detail::join_path(root_, key);
    if constexpr (detail::is_section<T>) {
      Describer sub(path);
      v.visit(sub);
      fields_.insert(fields_.end(), sub.fields_.begin(), sub.fields_.end());
    } else {
      Json j = Dumper::to_json(v);
      fields_.push_back({path, detail::type_name_of(j), j.dump(), std::move(allowed), doc ? doc : ""});
    }
  }
  std::string root_;
  std::vector<FieldDoc> fields_;
};

// Strictly loads `j` into `cfg` (fields absent from `j` keep their current values).
template <class T>
void load(const Json& j, T& cfg, const std::string& root = "") {
  Loader l(j, root);
  cfg.visit(l);
  l.finish();
}

template <class T>
Json dump(const T& cfg) {
  return Dumper::to_json(cfg);
}

template <class T>
std::vector<FieldDoc> describe(const T& cfg) {
  Describer d;
  T copy = cfg;
  copy.visit(d);
  return std::move(d.fields());
}

// RFC 7386-style merge: objects merge key by key, anything else replaces.
void merge_patch(Json& base, const Json& patch);

// "policy.gmm.modes=5" -> {"policy":{"gmm":{"modes":5}}}. The value is parsed as JSON when it is
// valid JSON (numbers, true/false, lists, quoted strings) and taken as a plain string otherwise.
Json parse_assignment(const std::string& assignment);

// Parses JSON text; the error names `source` and the position.
Json parse_text(const std::string& text, const std::string& source);
// Reads and parses a JSON file; errors name the file.
Json read_json_file(const std::string& path);

}  // namespace lotus::config
