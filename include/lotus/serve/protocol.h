// The wire format of `lotus serve` (docs/serve-protocol.md): each websocket message one msgpack map,
// held in memory as config::Json. Arrays travel in openpi's msgpack-numpy layout:
//   {"__ndarray__": true, "data": <bin>, "dtype": "<f4", "shape": [..]}
// with its four keys as msgpack bin (openpi packs them as Python bytes); str keys are read as well.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "lotus/core/config.h"
#include "lotus/serve/server.h"

namespace lotus::serve {

// Bytes per element of a supported numpy dtype string ("|u1", "|i1", "|b1", "<u2".."<u8", "<i2".."<i8",
// "<f2", "<f4", "<f8"); 0 for any other (big-endian, complex, object, ...).
size_t dtype_itemsize(const std::string& dtype);

// A msgpack message as JSON: maps (str or bin keys) become objects, str strings, bin binary, ints,
// floats, bools and nil themselves. Throws lotus::Error when the bytes are malformed, truncated or
// followed by more, nest deeper than 32, or hold an ext value, a map key that is neither str nor bin,
// or a str that is not UTF-8.
config::Json decode_message(std::string_view bytes);

// A JSON message as msgpack: binary as bin, str keys except in objects holding "__ndarray__", whose
// keys are bin (openpi's layout).
std::string encode_message(const config::Json& message);

// An array in the message layout above.
config::Json array_to_json(const NdArray& array);
// Reads an array from the message layout, checking it: the dtype supported, the shape of
// non-negative ints, the data length itemsize x product of shape. Errors name `what` ("obs 'image'").
NdArray array_from_json(const config::Json& j, const std::string& what);

enum class RequestType { metadata, start, step, reset, close };

// A request, its fields checked.
struct Request {
  RequestType type = RequestType::metadata;
  config::Json id;      // echoed in the reply (null when absent)
  int64_t session = 0;  // step, reset, close
  std::string task;     // start: task name or instruction
  ArrayMap obs;         // step
};

// The request in a decoded message. Throws lotus::Error naming the field that is missing or mistyped,
// or the array that is inconsistent; the reply's id is then message["id"] when there is one.
Request parse_request(const config::Json& message);

// {"id": id, "ok": true, ...body's fields}.
std::string ok_reply(const config::Json& id, const config::Json& body = config::Json::object());
// {"id": id, "ok": false, "error": message}.
std::string error_reply(const config::Json& id, const std::string& message);
// {"id": id, "ok": true, "action": array "<f8" [n], "skill": int, "skill_changed": bool}.
std::string step_reply(const config::Json& id, const StepOutput& out);

}  // namespace lotus::serve
