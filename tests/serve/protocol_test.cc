#include "lotus/serve/protocol.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "lotus/core/error.h"

namespace lotus::serve {
namespace {

using config::Json;

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) out += {digits[c >> 4], digits[c & 15]};
  return out;
}

std::string unhex(const std::string& h) {
  std::string out;
  for (size_t i = 0; i + 1 < h.size(); i += 2) out += char(std::stoi(h.substr(i, 2), nullptr, 16));
  return out;
}

// What Python's msgpack 1.0 packs for openpi's pack_array(np.array([1, 2], np.uint8)):
//   msgpack.packb({b"__ndarray__": True, b"data": b"\x01\x02", b"dtype": "|u1", b"shape": (2,)}).hex()
const char* kOpenpiU1 = "84c40b5f5f6e6461727261795f5fc3c40464617461c4020102c4056474797065a37c7531c40573686170659102";

TEST(Protocol, ArraysAreEncodedAsOpenpiPacksThem) {
  EXPECT_EQ(hex(encode_message(array_to_json({"|u1", {2}, "\x01\x02"}))), kOpenpiU1);
}

TEST(Protocol, ArraysAreReadWithBinOrStrKeys) {
  for (const Json& j : {decode_message(unhex(kOpenpiU1)),
                        decode_message(unhex("84ab5f5f6e6461727261795f5fc3a464617461c4020102a56474797065a37c7531a573"
                                             "686170659102"))}) {
    const NdArray a = array_from_json(j, "a");
    EXPECT_EQ(a.dtype, "|u1");
    EXPECT_EQ(a.shape, std::vector<int64_t>{2});
    EXPECT_EQ(a.data, "\x01\x02");
  }
}

TEST(Protocol, MessagesRoundTrip) {
  Json m = {{"id", {{"n", -3}, {"f", 0.5}}}, {"ok", true},
            {"big", uint64_t(1) << 63},      {"none", nullptr},
            {"list", {1, "two", false}},     {"bytes", Json::binary({0, 255, 7})}};
  EXPECT_EQ(decode_message(encode_message(m)), m);
  // Other keys stay str: {"id": 1, "ok": true} as Python packs it.
  EXPECT_EQ(hex(encode_message({{"id", 1}, {"ok", true}})), "82a2696401a26f6bc3");
}

TEST(Protocol, DtypeItemsize) {
  EXPECT_EQ(dtype_itemsize("|u1"), 1u);
  EXPECT_EQ(dtype_itemsize("|b1"), 1u);
  EXPECT_EQ(dtype_itemsize("<i4"), 4u);
  EXPECT_EQ(dtype_itemsize("<i8"), 8u);
  EXPECT_EQ(dtype_itemsize("<f4"), 4u);
  EXPECT_EQ(dtype_itemsize("<f8"), 8u);
  for (const char* bad : {">f4", "<u1", "|f8", "<b2", "<c8", "|O", "<U4", "f4", "<f3", ""})
    EXPECT_EQ(dtype_itemsize(bad), 0u) << bad;
}

void expect_error(const std::string& bytes, const std::string& needle) {
  try {
    decode_message(bytes);
    ADD_FAILURE() << "no error for " << hex(bytes);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Protocol, MalformedMessagesAreErrors) {
  expect_error("", "ends inside");
  expect_error("\xc1", "malformed");                         // a byte msgpack never uses
  expect_error(unhex("82a474797065"), "ends inside");        // truncated map
  expect_error(unhex("c0c0"), "1 bytes after");              // trailing bytes
  expect_error(unhex("d40100"), "ext");                      // fixext 1
  expect_error(unhex("8101c0"), "map key of type int");      // {1: nil}
  expect_error(unhex("a2c328"), "not UTF-8");                // invalid UTF-8 in a str
  expect_error(unhex("ddffffffff"), "");                     // an array claiming 2^32 items: refused, not allocated
  expect_error(std::string(40, '\x91') + "\xc0", "deeper");  // 40 nested arrays
}

TEST(Protocol, ArraysAreChecked) {
  auto error_of = [](Json j) -> std::string {
    try {
      array_from_json(j, "obs 'x'");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  Json good = array_to_json({"<f4", {2, 3}, std::string(24, '\0')});
  EXPECT_EQ(error_of(good), "");
  Json j = good;
  j["data"] = Json::binary(std::vector<uint8_t>(23));
  EXPECT_NE(error_of(j).find("obs 'x': 23 bytes of data, but shape [2,3] of <f4 needs 24"), std::string::npos);
  j = good;
  j["dtype"] = ">f4";
  EXPECT_NE(error_of(j).find("unsupported dtype '>f4'"), std::string::npos);
  j = good;
  j["shape"] = {2, -3};
  EXPECT_NE(error_of(j).find("non-negative"), std::string::npos);
  j = good;
  j["shape"] = {uint64_t(1) << 62, 8};
  EXPECT_NE(error_of(j).find("needs more than 2^64"), std::string::npos);
  j = good;
  j.erase("data");
  EXPECT_NE(error_of(j).find("field 'data' missing"), std::string::npos);
  j = good;
  j["data"] = "text";
  EXPECT_NE(error_of(j).find("field 'data' must be a bin, got str"), std::string::npos);
  EXPECT_NE(error_of(Json::array({1, 2})).find("must be an array map"), std::string::npos);
  // An empty array is fine.
  EXPECT_EQ(error_of(array_to_json({"|u1", {0, 3}, ""})), "");
}

TEST(Protocol, RequestsAreParsed) {
  Request r = parse_request({{"type", "start"}, {"id", "a"}, {"task", "pick"}});
  EXPECT_EQ(r.type, RequestType::start);
  EXPECT_EQ(r.id, "a");
  EXPECT_EQ(r.task, "pick");
  r = parse_request(
      {{"type", "step"}, {"session", 4}, {"obs", {{"state", array_to_json({"<f8", {1}, std::string(8, 0)})}}}});
  EXPECT_EQ(r.type, RequestType::step);
  EXPECT_TRUE(r.id.is_null());
  EXPECT_EQ(r.session, 4);
  ASSERT_EQ(r.obs.count("state"), 1u);
  EXPECT_EQ(r.obs["state"].shape, std::vector<int64_t>{1});
  EXPECT_EQ(parse_request({{"type", "close"}, {"session", 2}}).type, RequestType::close);

  auto error_of = [](Json j) -> std::string {
    try {
      parse_request(j);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of({{"type", "fly"}}), "unknown request type 'fly' (metadata, start, step, reset, close)");
  EXPECT_EQ(error_of({{"id", 1}}), "field 'type' missing");
  EXPECT_EQ(error_of({{"type", 3}}), "field 'type' must be a str, got int");
  EXPECT_EQ(error_of({{"type", "reset"}}), "field 'session' missing");
  EXPECT_EQ(error_of({{"type", "reset"}, {"session", 1.5}}), "field 'session' must be an int, got float");
  EXPECT_EQ(error_of({{"type", "start"}}), "field 'task' missing");
  EXPECT_EQ(error_of({{"type", "step"}, {"session", 1}}), "field 'obs' missing");
  EXPECT_EQ(error_of({{"type", "step"}, {"session", 1}, {"obs", {{"k", 1}}}}).rfind("obs 'k' must be an array map", 0),
            0u);
  EXPECT_EQ(error_of(Json::array()), "a request is a msgpack map, got array");
}

TEST(Protocol, Replies) {
  Json ok = decode_message(ok_reply(7, {{"session", 3}}));
  EXPECT_EQ(ok, Json({{"id", 7}, {"ok", true}, {"session", 3}}));
  Json err = decode_message(error_reply("x", "bad"));
  EXPECT_EQ(err, Json({{"id", "x"}, {"ok", false}, {"error", "bad"}}));
  StepOutput out;
  out.action = {1, 2, 3, 4, 5, 6, 7.5};
  out.skill = 2;
  out.skill_changed = true;
  Json step = decode_message(step_reply(nullptr, out));
  EXPECT_TRUE(step["id"].is_null());
  EXPECT_EQ(step["skill"], 2);
  EXPECT_EQ(step["skill_changed"], true);
  const NdArray a = array_from_json(step["action"], "action");
  EXPECT_EQ(a.dtype, "<f8");
  EXPECT_EQ(a.shape, std::vector<int64_t>{7});
  double last = 0;
  std::memcpy(&last, a.data.data() + 6 * sizeof(double), sizeof(double));
  EXPECT_EQ(last, 7.5);
}

}  // namespace
}  // namespace lotus::serve
