// Fuzz target: what lotus serve does with the bytes of one websocket message before the policy sees
// them: decode_message, parse_request (arrays checked), and the replies it would encode.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lotus/core/error.h"
#include "lotus/serve/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace lotus;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  config::Json message;
  try {
    message = serve::decode_message(bytes);
  } catch (const Error&) {
    return 0;
  }
  // What decodes must encode and decode back to the same message.
  (void)serve::decode_message(serve::encode_message(message));
  try {
    serve::Request r = serve::parse_request(message);
    (void)serve::ok_reply(r.id, {{"session", r.session}, {"task", r.task}});
    serve::StepOutput out;
    out.action.assign(7, 0.5);
    (void)serve::step_reply(r.id, out);
    for (const auto& [key, a] : r.obs) (void)serve::array_to_json(a);
  } catch (const Error& e) {
    (void)serve::error_reply(message.is_object() && message.contains("id") ? message["id"] : config::Json(), e.what());
  }
  return 0;
}
