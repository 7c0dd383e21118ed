#include "lotus/serve/protocol.h"

#include <limits>
#include <msgpack.hpp>
#include <utility>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"

namespace lotus::serve {
namespace {

using config::Json;

constexpr size_t kMaxDepth = 32;
constexpr size_t kMaxDims = 32;

// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t n = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;
    for (size_t k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

std::string utf8_string(const char* p, size_t n) {
  std::string s(p, n);
  if (!is_utf8(s)) throw Error("a msgpack str that is not UTF-8 (send bytes as bin)");
  return s;
}

const char* msgpack_type_name(msgpack::type::object_type t) {
  switch (t) {
    case msgpack::type::NIL:
      return "nil";
    case msgpack::type::BOOLEAN:
      return "bool";
    case msgpack::type::POSITIVE_INTEGER:
    case msgpack::type::NEGATIVE_INTEGER:
      return "int";
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return "float";
    case msgpack::type::STR:
      return "str";
    case msgpack::type::BIN:
      return "bin";
    case msgpack::type::ARRAY:
      return "array";
    case msgpack::type::MAP:
      return "map";
    case msgpack::type::EXT:
      return "ext";
  }
  return "unknown";
}

Json to_json(const msgpack::object& o) {
  switch (o.type) {
    case msgpack::type::NIL:
      return nullptr;
    case msgpack::type::BOOLEAN:
      return o.via.boolean;
    case msgpack::type::POSITIVE_INTEGER:
      return o.via.u64;
    case msgpack::type::NEGATIVE_INTEGER:
      return o.via.i64;
    case msgpack::type::FLOAT32:
    case msgpack::type::FLOAT64:
      return o.via.f64;
    case msgpack::type::STR:
      return utf8_string(o.via.str.ptr, o.via.str.size);
    case msgpack::type::BIN: {
      const auto* p = reinterpret_cast<const uint8_t*>(o.via.bin.ptr);
      return Json::binary(std::vector<uint8_t>(p, p + o.via.bin.size));
    }
    case msgpack::type::ARRAY: {
      Json a = Json::array();
      for (uint32_t i = 0; i < o.via.array.size; ++i) a.push_back(to_json(o.via.array.ptr[i]));
      return a;
    }
    case msgpack::type::MAP: {
      Json m = Json::object();
      for (uint32_t i = 0; i < o.via.map.size; ++i) {
        const msgpack::object& k = o.via.map.ptr[i].key;
        std::string key;
        if (k.type == msgpack::type::STR)
          key = utf8_string(k.via.str.ptr, k.via.str.size);
        else if (k.type == msgpack::type::BIN)
          key = utf8_string(k.via.bin.ptr, k.via.bin.size);
        else
          throw Error(std::string("a map key of type ") + msgpack_type_name(k.type) + " (keys are str or bin)");
        m[key] = to_json(o.via.map.ptr[i].val);
      }
      return m;
    }
    case msgpack::type::EXT:
      break;
  }
  throw Error(std::string("a msgpack value of type ") + msgpack_type_name(o.type) + " (not used by this protocol)");
}

using Packer = msgpack::packer<msgpack::sbuffer>;

void pack_bytes_as_bin(Packer& p, const std::string& s) {
  p.pack_bin(static_cast<uint32_t>(s.size()));
  p.pack_bin_body(s.data(), static_cast<uint32_t>(s.size()));
}

void pack_json(Packer& p, const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
    case Json::value_t::discarded:
      p.pack_nil();
      return;
    case Json::value_t::boolean:
      j.get<bool>() ? p.pack_true() : p.pack_false();
      return;
    case Json::value_t::number_integer:
      p.pack_int64(j.get<int64_t>());
      return;
    case Json::value_t::number_unsigned:
      p.pack_uint64(j.get<uint64_t>());
      return;
    case Json::value_t::number_float:
      p.pack_double(j.get<double>());
      return;
    case Json::value_t::string: {
      const auto& s = j.get_ref<const std::string&>();
      p.pack_str(static_cast<uint32_t>(s.size()));
      p.pack_str_body(s.data(), static_cast<uint32_t>(s.size()));
      return;
    }
    case Json::value_t::binary: {
      const auto& b = j.get_binary();
      p.pack_bin(static_cast<uint32_t>(b.size()));
      p.pack_bin_body(reinterpret_cast<const char*>(b.data()), static_cast<uint32_t>(b.size()));
      return;
    }
    case Json::value_t::array:
      p.pack_array(static_cast<uint32_t>(j.size()));
      for (const auto& e : j) pack_json(p, e);
      return;
    case Json::value_t::object: {
      const bool bin_keys = j.contains("__ndarray__");
      p.pack_map(static_cast<uint32_t>(j.size()));
      for (const auto& [k, v] : j.items()) {
        if (bin_keys) {
          pack_bytes_as_bin(p, k);
        } else {
          p.pack_str(static_cast<uint32_t>(k.size()));
          p.pack_str_body(k.data(), static_cast<uint32_t>(k.size()));
        }
        pack_json(p, v);
      }
      return;
    }
  }
}

const char* json_type_name(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "nil";
    case Json::value_t::boolean:
      return "bool";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
      return "int";
    case Json::value_t::number_float:
      return "float";
    case Json::value_t::string:
      return "str";
    case Json::value_t::binary:
      return "bin";
    case Json::value_t::array:
      return "array";
    case Json::value_t::object:
      return "map";
    default:
      return "unknown";
  }
}

bool is_int(const Json& j) { return j.is_number_integer(); }  // signed or unsigned, not bool or float

int64_t to_int64(const Json& j, const std::string& what) {
  if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
    throw Error(what + " is out of range");
  return j.get<int64_t>();
}

const Json& field(const Json& m, const char* key, const char* expected, bool (*ok)(const Json&)) {
  auto it = m.find(key);
  if (it == m.end()) throw Error(std::string("field '") + key + "' missing");
  if (!ok(*it)) throw Error(std::string("field '") + key + "' must be " + expected + ", got " + json_type_name(*it));
  return *it;
}

}  // namespace

size_t dtype_itemsize(const std::string& d) {
  if (d.size() != 3) return 0;
  const char order = d[0], kind = d[1];
  const size_t size = d[2] >= '1' && d[2] <= '9' ? size_t(d[2] - '0') : 0;
  if (size != 1 && size != 2 && size != 4 && size != 8) return 0;
  // numpy writes '|' for one-byte types and '<' for the others on little-endian machines.
  if ((size == 1) != (order == '|') || (order != '|' && order != '<')) return 0;
  switch (kind) {
    case 'u':
    case 'i':
      return size;
    case 'b':
      return size == 1 ? 1 : 0;
    case 'f':
      return size >= 2 ? size : 0;
    default:
      return 0;
  }
}

Json decode_message(std::string_view bytes) {
  const size_t n = bytes.size();
  // Bound what a declared size may make msgpack allocate: no container holds more items than bytes.
  const msgpack::unpack_limit limit(n, n / 2, n, n, 0, kMaxDepth);
  size_t offset = 0;
  msgpack::object_handle handle;
  try {
    handle = msgpack::unpack(bytes.data(), n, offset, nullptr, nullptr, limit);
  } catch (const msgpack::insufficient_bytes&) {
    throw Error("malformed msgpack: the message ends inside a value");
  } catch (const msgpack::depth_size_overflow&) {
    throw Error(strings::format("malformed msgpack: nested deeper than %zu", kMaxDepth));
  } catch (const msgpack::ext_size_overflow&) {
    throw Error("a msgpack value of type ext (not used by this protocol)");
  } catch (const std::exception& e) {
    throw Error(std::string("malformed msgpack: ") + e.what());
  }
  if (offset != n) throw Error(strings::format("malformed msgpack: %zu bytes after the message", n - offset));
  return to_json(handle.get());
}

std::string encode_message(const Json& message) {
  msgpack::sbuffer buffer;
  Packer p(buffer);
  pack_json(p, message);
  return std::string(buffer.data(), buffer.size());
}

Json array_to_json(const NdArray& a) {
  Json j = Json::object();
  j["__ndarray__"] = true;
  j["data"] = Json::binary(std::vector<uint8_t>(a.data.begin(), a.data.end()));
  j["dtype"] = a.dtype;
  j["shape"] = a.shape;
  return j;
}

NdArray array_from_json(const Json& j, const std::string& what) {
  if (!j.is_object() || !j.contains("__ndarray__"))
    throw Error(what + " must be an array map {\"__ndarray__\": true, \"data\", \"dtype\", \"shape\"}, got " +
                json_type_name(j));
  try {
    const Json& flag = j["__ndarray__"];
    if (!flag.is_boolean() || !flag.get<bool>()) throw Error("'__ndarray__' must be true");
    NdArray a;
    a.dtype = field(j, "dtype", "a str", [](const Json& v) { return v.is_string(); }).get<std::string>();
    const size_t itemsize = dtype_itemsize(a.dtype);
    if (itemsize == 0)
      throw Error("unsupported dtype '" + a.dtype +
                  "' (supported: |u1 |i1 |b1 <u2 <u4 <u8 <i2 <i4 <i8 <f2 <f4 <f8: little-endian, C order)");
    const Json& shape = field(j, "shape", "an array of ints", [](const Json& v) { return v.is_array(); });
    if (shape.size() > kMaxDims) throw Error(strings::format("'shape' has more than %zu dimensions", kMaxDims));
    uint64_t count = 1;
    bool overflow = false;
    for (const Json& d : shape) {
      if (!is_int(d) || (d.is_number_integer() && !d.is_number_unsigned() && d.get<int64_t>() < 0))
        throw Error("'shape' must hold non-negative ints, got " + shape.dump());
      const int64_t v = to_int64(d, "'shape'");
      a.shape.push_back(v);
      if (v != 0 && count > std::numeric_limits<uint64_t>::max() / uint64_t(v)) overflow = true;
      count *= uint64_t(v);
    }
    const Json& data = field(j, "data", "a bin", [](const Json& v) { return v.is_binary(); });
    const auto& bytes = data.get_binary();
    if (overflow || count > std::numeric_limits<uint64_t>::max() / itemsize || count * itemsize != bytes.size())
      throw Error(strings::format("%zu bytes of data, but shape %s of %s needs ", bytes.size(), shape.dump().c_str(),
                                  a.dtype.c_str()) +
                  (overflow ? std::string("more than 2^64") : std::to_string(count * itemsize)));
    a.data.assign(bytes.begin(), bytes.end());
    return a;
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

Request parse_request(const Json& m) {
  if (!m.is_object()) throw Error(std::string("a request is a msgpack map, got ") + json_type_name(m));
  Request r;
  if (auto it = m.find("id"); it != m.end()) r.id = *it;
  const auto& type =
      field(m, "type", "a str", [](const Json& v) { return v.is_string(); }).get_ref<const std::string&>();
  if (type == "metadata") {
    r.type = RequestType::metadata;
  } else if (type == "start") {
    r.type = RequestType::start;
    r.task = field(m, "task", "a str", [](const Json& v) { return v.is_string(); }).get<std::string>();
  } else if (type == "step" || type == "reset" || type == "close") {
    r.type = type == "step" ? RequestType::step : type == "reset" ? RequestType::reset : RequestType::close;
    r.session = to_int64(field(m, "session", "an int", is_int), "field 'session'");
    if (r.type == RequestType::step) {
      const Json& obs = field(m, "obs", "a map of arrays", [](const Json& v) { return v.is_object(); });
      for (const auto& [key, value] : obs.items()) r.obs[key] = array_from_json(value, "obs '" + key + "'");
    }
  } else {
    throw Error("unknown request type '" + type + "' (metadata, start, step, reset, close)");
  }
  return r;
}

std::string ok_reply(const Json& id, const Json& body) {
  Json reply = Json::object();
  reply["id"] = id;
  reply["ok"] = true;
  if (body.is_object())
    for (const auto& [k, v] : body.items())
      if (k != "id" && k != "ok") reply[k] = v;
  return encode_message(reply);
}

std::string error_reply(const Json& id, const std::string& message) {
  Json reply = Json::object();
  reply["id"] = id;
  reply["ok"] = false;
  // Messages may quote what a client sent; keep the reply decodable as UTF-8 whatever it holds.
  reply["error"] = is_utf8(message) ? message : Json(message).dump(-1, ' ', true, Json::error_handler_t::replace);
  return encode_message(reply);
}

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "arrays travel little-endian: copied as they lie in memory");

std::string step_reply(const Json& id, const StepOutput& out) {
  NdArray action;
  action.dtype = "<f8";
  action.shape = {int64_t(out.action.size())};
  action.data.assign(reinterpret_cast<const char*>(out.action.data()), out.action.size() * sizeof(double));
  Json body = Json::object();
  body["action"] = array_to_json(action);
  body["skill"] = out.skill;
  body["skill_changed"] = out.skill_changed;
  return ok_reply(id, body);
}

}  // namespace lotus::serve
