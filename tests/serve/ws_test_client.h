// A blocking websocket test client of lotus serve (websocketpp's client): send a request, wait for
// the reply. Shared by the server's and the policy backend's tests.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "lotus/core/config.h"
#include "lotus/core/error.h"
#include "lotus/serve/protocol.h"

namespace lotus::serve::test {

using Hdl = websocketpp::connection_hdl;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

// One websocket connection with blocking send/receive; its io loop runs on its own thread.
class Connection {
 public:
  explicit Connection(int port) {
    ws_.clear_access_channels(websocketpp::log::alevel::all);
    ws_.clear_error_channels(websocketpp::log::elevel::all);
    ws_.init_asio();
    ws_.set_open_handler([this](Hdl) { update([&] { open_ = true; }); });
    ws_.set_fail_handler([this](Hdl) { update([&] { closed_ = true; }); });
    ws_.set_close_handler([this](Hdl h) {
      const int code = ws_.get_con_from_hdl(h)->get_remote_close_code();
      update([&] { closed_ = true, close_code_ = code; });
    });
    ws_.set_message_handler(
        [this](Hdl, WsClient::message_ptr m) { update([&] { inbox_.push_back(m->get_payload()); }); });
    websocketpp::lib::error_code ec;
    auto con = ws_.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (ec) throw Error("test client: " + ec.message());
    hdl_ = con->get_handle();
    ws_.connect(con);
    thread_ = std::thread([this] { ws_.run(); });
    if (!wait([&] { return open_ || closed_; }) || !open_) throw Error("test client: cannot connect");
  }

  ~Connection() {
    close();
    ws_.stop();
    thread_.join();
  }

  void send_bytes(std::string bytes, websocketpp::frame::opcode::value op = websocketpp::frame::opcode::binary) {
    asio::post(ws_.get_io_service(), [this, bytes = std::move(bytes), op] {
      websocketpp::lib::error_code ec;
      ws_.send(hdl_, bytes, op, ec);
    });
  }
  void send(const config::Json& message) { send_bytes(encode_message(message)); }

  // The next reply; a null Json when none comes within 5 s.
  config::Json receive() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_for(lock, std::chrono::seconds(5), [&] { return !inbox_.empty(); })) {
      ADD_FAILURE() << "no reply within 5 s";
      return config::Json();
    }
    std::string bytes = std::move(inbox_.front());
    inbox_.pop_front();
    return decode_message(bytes);
  }
  config::Json call(const config::Json& message) {
    send(message);
    return receive();
  }

  void close() {
    asio::post(ws_.get_io_service(), [this] {
      websocketpp::lib::error_code ec;
      ws_.close(hdl_, websocketpp::close::status::normal, "", ec);
    });
    wait([&] { return closed_; });
  }
  // Whether the connection closed (within 5 s), and the server's close code.
  bool wait_closed() {
    return wait([&] { return closed_; });
  }
  int close_code() {
    std::lock_guard<std::mutex> lock(mutex_);
    return close_code_;
  }

 private:
  template <class F>
  void update(F f) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      f();
    }
    changed_.notify_all();
  }
  template <class P>
  bool wait(P done) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(5), done);
  }

  WsClient ws_;
  Hdl hdl_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::string> inbox_;
  bool open_ = false, closed_ = false;
  int close_code_ = 0;
};

}  // namespace lotus::serve::test
