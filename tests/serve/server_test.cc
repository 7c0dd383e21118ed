// The server against the fake policy of fake_backend.h, through websocketpp's client.
#include "lotus/serve/server.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "fake_backend.h"
#include "lotus/core/error.h"
#include "lotus/serve/protocol.h"
#include "ws_test_client.h"

namespace lotus::serve {
namespace {

using config::Json;
using Clock = std::chrono::steady_clock;
using test::Connection;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A server on a free port, running on its own thread.
struct Running {
  explicit Running(ServerOptions o = {}) : server(backend, o) {
    server.start();
    thread = std::thread([this] { server.run(); });
  }
  ~Running() {
    server.stop();
    thread.join();
  }
  test::FakeBackend backend;
  Server server;
  std::thread thread;
};

Json obs_state(std::vector<double> v) {
  NdArray a{"<f8", {int64_t(v.size())}, std::string(v.size() * sizeof(double), '\0')};
  std::memcpy(a.data.data(), v.data(), a.data.size());
  return {{"state", array_to_json(a)}};
}

Json step_request(int64_t session, std::vector<double> state, Json id = 1) {
  return {{"type", "step"}, {"id", id}, {"session", session}, {"obs", obs_state(std::move(state))}};
}

std::vector<double> action_of(const Json& reply) {
  const NdArray a = array_from_json(reply.at("action"), "action");
  EXPECT_EQ(a.dtype, "<f8");
  std::vector<double> v(a.data.size() / sizeof(double));
  std::memcpy(v.data(), a.data.data(), a.data.size());
  return v;
}

int64_t start_session(Connection& c, const std::string& task = "pick") {
  Json r = c.call({{"type", "start"}, {"id", "s"}, {"task", task}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  return r.value("session", int64_t(-1));
}

// Waits up to 2 s for `session` to be closed in the backend.
bool closed_in_backend(const test::FakeBackend& b, int64_t session) {
  const auto t0 = Clock::now();
  for (;;) {
    for (int64_t s : b.closed())
      if (s == session) return true;
    if (seconds_since(t0) > 2) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(Server, Metadata) {
  Running r;
  EXPECT_GT(r.server.port(), 0);
  Connection c(r.server.port());
  Json reply = c.call({{"type", "metadata"}, {"id", "m1"}});
  EXPECT_EQ(reply["id"], "m1");
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(reply["metadata"]["name"], "fake");
}

TEST(Server, StartStepResetClose) {
  Running r;
  Connection c(r.server.port());
  Json started = c.call({{"type", "start"}, {"id", 5}, {"task", "pick"}});
  ASSERT_EQ(started["ok"], true) << started.dump();
  EXPECT_EQ(started["id"], 5);
  EXPECT_EQ(started["task"], Json({{"name", "pick"}, {"language", "do pick"}}));
  const int64_t s = started["session"];
  for (int n = 0; n < 4; ++n) {
    Json reply = c.call(step_request(s, {1, 2, 3.5}, n));
    ASSERT_EQ(reply["ok"], true) << reply.dump();
    EXPECT_EQ(reply["id"], n);
    EXPECT_EQ(action_of(reply), (std::vector<double>{0, 0, 6.5, 1 + 4 + 10.5, double(s), double(n), 1}));
    EXPECT_EQ(reply["skill"], n % 3);
    EXPECT_EQ(reply["skill_changed"], n % 3 == 0);
  }
  EXPECT_EQ(c.call({{"type", "reset"}, {"id", "r"}, {"session", s}}), Json({{"id", "r"}, {"ok", true}}));
  EXPECT_EQ(action_of(c.call(step_request(s, {1})))[5], 0);
  EXPECT_EQ(c.call({{"type", "close"}, {"id", "c"}, {"session", s}}), Json({{"id", "c"}, {"ok", true}}));
  EXPECT_EQ(r.backend.closed(), std::vector<int64_t>{s});
  Json after = c.call(step_request(s, {1}));
  EXPECT_EQ(after["ok"], false);
  EXPECT_EQ(after["error"], "unknown session " + std::to_string(s));
}

TEST(Server, RequestsOfOneSessionKeepTheirOrder) {
  Running r;
  Connection c(r.server.port());
  const int64_t s = start_session(c);
  // Sent back to back: the second step waits for the reset, the third for the second.
  c.send(step_request(s, {1}, 1));
  c.send(step_request(s, {1}, 2));
  c.send({{"type", "reset"}, {"id", 3}, {"session", s}});
  c.send(step_request(s, {1}, 4));
  c.send(step_request(s, {1}, 5));
  std::map<int, Json> replies;
  for (int i = 0; i < 5; ++i) {
    Json reply = c.receive();
    replies[reply["id"].get<int>()] = reply;
  }
  EXPECT_EQ(action_of(replies[1])[5], 0);
  EXPECT_EQ(action_of(replies[2])[5], 1);
  EXPECT_EQ(replies[3]["ok"], true);
  EXPECT_EQ(action_of(replies[4])[5], 0);
  EXPECT_EQ(action_of(replies[5])[5], 1);
}

TEST(Server, BadRequestsGetErrorRepliesAndTheConnectionGoesOn) {
  Running r;
  Connection c(r.server.port());
  const int64_t s = start_session(c);
  Json bad_length = step_request(s, {1, 2}, "len");
  bad_length["obs"]["state"]["shape"] = {3};
  Json big_endian = step_request(s, {1}, "be");
  big_endian["obs"]["state"]["dtype"] = ">f8";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\xc1", "malformed msgpack"},
      {std::string("\x82\xa4type", 6), "ends inside"},
      {encode_message(Json::array({1, 2})), "a request is a msgpack map, got array"},
      {encode_message({{"id", 1}}) + "\xc0", "1 bytes after the message"},
      {encode_message({{"type", "fly"}, {"id", 7}}), "unknown request type 'fly'"},
      {encode_message({{"type", "step"}, {"id", 8}}), "field 'session' missing"},
      {encode_message({{"type", "step"}, {"id", 9}, {"session", "one"}, {"obs", Json::object()}}),
       "field 'session' must be an int, got str"},
      {encode_message({{"type", "start"}, {"task", 3}}), "field 'task' must be a str, got int"},
      {encode_message(step_request(999, {1})), "unknown session 999"},
      {encode_message(bad_length), "obs 'state': 16 bytes of data, but shape [3] of <f8 needs 24"},
      {encode_message(big_endian), "unsupported dtype '>f8'"},
      {encode_message({{"type", "start"}, {"task", "unknown"}}), "unknown task 'unknown'"},
      {encode_message({{"type", "step"}, {"session", s}, {"obs", Json::object()}}), "obs 'state' missing"},
      {encode_message({{"type", "step"}, {"session", s}, {"obs", {{"throw", array_to_json({"|u1", {0}, ""})}}}}),
       "fake policy: asked to throw"},
  };
  for (const auto& [bytes, needle] : cases) {
    c.send_bytes(bytes);
    Json reply = c.receive();
    EXPECT_EQ(reply["ok"], false) << needle;
    EXPECT_NE(reply.value("error", "").find(needle), std::string::npos) << reply.dump();
  }
  // Ids come back with errors too, once the message is a map.
  EXPECT_EQ(c.call({{"type", "fly"}, {"id", {{"k", "v"}}}})["id"], Json({{"k", "v"}}));
  c.send_bytes("{\"type\": \"metadata\"}", websocketpp::frame::opcode::text);
  EXPECT_NE(c.receive().value("error", "").find("binary frames"), std::string::npos);
  // Still serving this connection and its session.
  EXPECT_EQ(c.call({{"type", "metadata"}})["ok"], true);
  Json reply = c.call(step_request(s, {2}));
  EXPECT_EQ(reply["ok"], true) << reply.dump();
  EXPECT_EQ(action_of(reply)[2], 2);
}

TEST(Server, OversizedMessageClosesWith1009) {
  ServerOptions o;
  o.max_message_bytes = 1024;
  Running r(o);
  Connection c(r.server.port());
  const int64_t s = start_session(c);
  c.send(step_request(s, std::vector<double>(200, 1.0)));
  ASSERT_TRUE(c.wait_closed());
  EXPECT_EQ(c.close_code(), 1009);
  EXPECT_TRUE(closed_in_backend(r.backend, s));
  Connection again(r.server.port());
  EXPECT_EQ(again.call({{"type", "metadata"}})["ok"], true);
}

TEST(Server, StepsOfTwoConnectionsRunInOneBatch) {
  ServerOptions o;
  o.batch_wait_ms = 3000;  // long: the batch must run as soon as both sessions have a step
  Running r(o);
  Connection a(r.server.port()), b(r.server.port());
  const int64_t sa = start_session(a), sb = start_session(b);
  const auto t0 = Clock::now();
  a.send(step_request(sa, {1}));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  b.send(step_request(sb, {2}));
  Json ra = a.receive(), rb = b.receive();
  EXPECT_LT(seconds_since(t0), 1.5);
  EXPECT_EQ(r.backend.batch_sizes(), std::vector<size_t>{2});
  EXPECT_EQ(action_of(ra)[4], sa);
  EXPECT_EQ(action_of(ra)[2], 1);
  EXPECT_EQ(action_of(rb)[4], sb);
  EXPECT_EQ(action_of(rb)[2], 2);
}

TEST(Server, ABatchWaitsAtMostBatchWait) {
  ServerOptions o;
  o.batch_wait_ms = 100;
  Running r(o);
  Connection a(r.server.port()), b(r.server.port());
  const int64_t sa = start_session(a);
  start_session(b);  // open, but not stepping
  const auto t0 = Clock::now();
  EXPECT_EQ(a.call(step_request(sa, {1}))["ok"], true);
  const double waited = seconds_since(t0);
  EXPECT_GE(waited, 0.09);
  EXPECT_LT(waited, 1.0);
  EXPECT_EQ(r.backend.batch_sizes(), std::vector<size_t>{1});
}

TEST(Server, IdleSessionsExpire) {
  ServerOptions o;
  o.session_timeout_s = 0.2;
  Running r(o);
  Connection c(r.server.port());
  const int64_t s = start_session(c);
  EXPECT_TRUE(closed_in_backend(r.backend, s));
  Json reply = c.call(step_request(s, {1}));
  EXPECT_EQ(reply["ok"], false);
  EXPECT_NE(reply.value("error", "").find("expired"), std::string::npos) << reply.dump();
}

TEST(Server, MaxSessions) {
  ServerOptions o;
  o.max_sessions = 2;
  Running r(o);
  Connection a(r.server.port()), b(r.server.port());
  const int64_t s1 = start_session(a);
  start_session(b);
  Json refused = a.call({{"type", "start"}, {"task", "pick"}});
  EXPECT_EQ(refused["ok"], false);
  EXPECT_NE(refused.value("error", "").find("too many sessions"), std::string::npos) << refused.dump();
  EXPECT_EQ(a.call({{"type", "close"}, {"session", s1}})["ok"], true);
  EXPECT_GT(start_session(a), 0);
}

TEST(Server, AnotherConnectionCannotUseMySession) {
  Running r;
  Connection mine(r.server.port()), other(r.server.port());
  const int64_t s = start_session(mine);
  for (const Json& request :
       {step_request(s, {1}), Json({{"type", "reset"}, {"session", s}}), Json({{"type", "close"}, {"session", s}})}) {
    Json reply = other.call(request);
    EXPECT_EQ(reply["ok"], false);
    EXPECT_EQ(reply["error"], "session " + std::to_string(s) + " belongs to another connection");
  }
  EXPECT_EQ(mine.call(step_request(s, {1}))["ok"], true);
  EXPECT_TRUE(r.backend.closed().empty());
}

TEST(Server, ClosingAConnectionClosesItsSessions) {
  Running r;
  Connection keep(r.server.port());
  const int64_t kept = start_session(keep);
  int64_t s1, s2;
  {
    Connection c(r.server.port());
    s1 = start_session(c);
    s2 = start_session(c);
  }
  EXPECT_TRUE(closed_in_backend(r.backend, s1));
  EXPECT_TRUE(closed_in_backend(r.backend, s2));
  EXPECT_EQ(keep.call(step_request(kept, {1}))["ok"], true);
  EXPECT_EQ(r.backend.closed().size(), 2u);
}

TEST(Server, StopReturnsPromptlyAndClosesEverything) {
  auto r = std::make_unique<Running>();
  Connection c(r->server.port());
  const int64_t s = start_session(c);
  const auto t0 = Clock::now();
  r->server.stop();
  r->thread.join();
  EXPECT_LT(seconds_since(t0), 1.5);
  EXPECT_TRUE(c.wait_closed());
  EXPECT_EQ(c.close_code(), 1001);
  EXPECT_EQ(r->backend.closed(), std::vector<int64_t>{s});
  r->thread = std::thread([] {});  // ~Running joins it; stop() again is harmless
}

TEST(Server, StartFailsNamingHostAndPort) {
  Running r;
  test::FakeBackend backend;
  ServerOptions o;
  o.port = r.server.port();
  Server second(backend, o);
  try {
    second.start();
    FAIL() << "a second server bound the same port";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(o.port)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lotus::serve
