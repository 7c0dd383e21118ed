// Two threads: the io thread (run()) owns websocketpp's endpoint and every connection; it parses
// requests and queues them. The inference thread owns the sessions and is the only caller of the
// Backend; its replies go back to the io thread through asio::post, which is the one thing websocketpp
// lets other threads do safely.
#include "lotus/serve/server.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <set>
#include <thread>
#include <utility>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/core/strings.h"
#include "lotus/serve/protocol.h"

namespace lotus::serve {
namespace {

using Clock = std::chrono::steady_clock;
using Hdl = websocketpp::connection_hdl;
using Endpoint = websocketpp::server<websocketpp::config::asio>;

// A request waiting for the inference thread, or the news that a connection closed.
struct Job {
  int64_t conn = 0;
  bool disconnected = false;
  Request request;
  bool is_step() const { return !disconnected && request.type == RequestType::step; }
  bool has_session() const {
    return !disconnected && (request.type == RequestType::step || request.type == RequestType::reset ||
                             request.type == RequestType::close);
  }
};

struct Session {
  int64_t conn = 0;
  Clock::time_point last_request;
};

// The message of an exception thrown by the Backend.
std::string backend_error(const std::exception& e) {
  if (dynamic_cast<const Error*>(&e)) return e.what();
  LOTUS_LOG(warn) << "serve: the policy failed: " << e.what();
  return std::string("internal error in the policy: ") + e.what();
}

}  // namespace

struct Server::Impl {
  Impl(Backend& b, ServerOptions o) : backend(b), options(std::move(o)) {}

  Backend& backend;
  const ServerOptions options;
  Endpoint endpoint;
  int port = 0;

  // Shared between threads, under `mutex`.
  std::mutex mutex;
  std::condition_variable wake;  // a job queued, or stopping
  std::deque<Job> queue;
  bool started = false;
  bool stopping = false;

  // run()'s state, for the destructor.
  std::mutex run_mutex;
  std::condition_variable run_done;
  bool running = false;

  // The io thread's.
  std::map<Hdl, int64_t, std::owner_less<Hdl>> conn_of;
  std::map<int64_t, Hdl> connections;
  int64_t next_conn = 1;
  bool closing_all = false;
  std::unique_ptr<asio::steady_timer> stop_deadline;

  // The inference thread's.
  std::thread inference;
  std::map<int64_t, Session> sessions;
  std::map<int64_t, int64_t> expired;  // session -> its connection, for a clearer error
  int64_t next_session = 1;

  // --- io thread ---------------------------------------------------------------------------------

  void send_now(Hdl hdl, const std::string& payload) {
    websocketpp::lib::error_code ec;
    endpoint.send(hdl, payload, websocketpp::frame::opcode::binary, ec);  // fails only once closing
  }

  void on_open(Hdl hdl) {
    const int64_t id = next_conn++;
    conn_of[hdl] = id;
    connections[id] = hdl;
    LOTUS_LOG(debug) << "serve: connection " << id << " open";
  }

  void on_gone(Hdl hdl) {
    auto it = conn_of.find(hdl);
    if (it == conn_of.end()) return;  // failed before its handshake ended
    const int64_t id = it->second;
    connections.erase(id);
    conn_of.erase(it);
    LOTUS_LOG(debug) << "serve: connection " << id << " closed";
    Job job;
    job.conn = id;
    job.disconnected = true;
    enqueue(std::move(job));
    if (closing_all && connections.empty()) endpoint.stop();
  }

  void on_message(Hdl hdl, Endpoint::message_ptr message) {
    auto it = conn_of.find(hdl);
    if (it == conn_of.end() || closing_all) return;
    config::Json id;
    try {
      if (message->get_opcode() != websocketpp::frame::opcode::binary)
        throw Error("a text frame: requests are msgpack maps in binary frames");
      const config::Json m = decode_message(message->get_payload());
      if (m.is_object() && m.contains("id")) id = m["id"];
      Job job;
      job.conn = it->second;
      job.request = parse_request(m);
      enqueue(std::move(job));
    } catch (const std::exception& e) {
      send_now(hdl, error_reply(id, e.what()));
    }
  }

  // Stops accepting and closes every connection; the io loop ends when they are gone (or after 1 s).
  void close_all() {
    closing_all = true;
    websocketpp::lib::error_code ec;
    endpoint.stop_listening(ec);
    for (const auto& [id, hdl] : connections)
      endpoint.close(hdl, websocketpp::close::status::going_away, "server stopping", ec);
    if (connections.empty()) {
      endpoint.stop();
      return;
    }
    stop_deadline = std::make_unique<asio::steady_timer>(endpoint.get_io_service(), std::chrono::seconds(1));
    stop_deadline->async_wait([this](const asio::error_code&) { endpoint.stop(); });
  }

  // --- any thread --------------------------------------------------------------------------------

  void enqueue(Job job) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      queue.push_back(std::move(job));
    }
    wake.notify_one();
  }

  void reply(int64_t conn, std::string payload) {
    asio::post(endpoint.get_io_service(), [this, conn, payload = std::move(payload)] {
      if (auto it = connections.find(conn); it != connections.end()) send_now(it->second, payload);
    });
  }

  // --- inference thread --------------------------------------------------------------------------

  // Closes the sessions idle for session_timeout_s; returns when the next one would expire.
  Clock::time_point expire_idle() {
    const auto now = Clock::now();
    auto next = now + std::chrono::hours(1);
    if (options.session_timeout_s <= 0) return next;
    const auto timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(std::min(options.session_timeout_s, 1e9)));
    for (auto it = sessions.begin(); it != sessions.end();) {
      const auto due = it->second.last_request + timeout;
      if (due > now) {
        next = std::min(next, due);
        ++it;
        continue;
      }
      LOTUS_LOG(info) << "serve: session " << it->first << " expired";
      expired[it->first] = it->second.conn;
      close_in_backend(it->first);
      it = sessions.erase(it);
    }
    return next;
  }

  void close_in_backend(int64_t session) {
    try {
      backend.close(session);
    } catch (const std::exception& e) {
      LOTUS_LOG(warn) << "serve: closing session " << session << ": " << backend_error(e);
    }
  }

  // Empty when `job`'s connection may use its session (which counts as used now); else the error message.
  std::string check_session(const Job& job) {
    const int64_t s = job.request.session;
    auto it = sessions.find(s);
    if (it == sessions.end()) {
      auto e = expired.find(s);
      if (e != expired.end() && e->second == job.conn)
        return strings::format("session %lld expired (no request for %g s); start a new one", (long long)s,
                               options.session_timeout_s);
      return strings::format("unknown session %lld", (long long)s);
    }
    if (it->second.conn != job.conn) return strings::format("session %lld belongs to another connection", (long long)s);
    it->second.last_request = Clock::now();
    return "";
  }

  void handle(Job& job) {
    if (job.disconnected) {
      for (auto it = sessions.begin(); it != sessions.end();) {
        if (it->second.conn != job.conn) {
          ++it;
          continue;
        }
        close_in_backend(it->first);
        it = sessions.erase(it);
      }
      for (auto it = expired.begin(); it != expired.end();) it = it->second == job.conn ? expired.erase(it) : ++it;
      return;
    }
    const Request& r = job.request;
    try {
      if (r.type == RequestType::metadata) {
        reply(job.conn, ok_reply(r.id, {{"metadata", backend.metadata()}}));
      } else if (r.type == RequestType::start) {
        if (sessions.size() >= size_t(std::max(0, options.max_sessions)))
          throw Error(
              strings::format("too many sessions: the server allows %d at once (max_sessions)", options.max_sessions));
        const int64_t s = next_session++;
        config::Json task = backend.open(s, r.task);
        sessions[s] = Session{job.conn, Clock::now()};
        reply(job.conn, ok_reply(r.id, {{"session", s}, {"task", std::move(task)}}));
      } else {
        if (std::string e = check_session(job); !e.empty()) throw Error(e);
        if (r.type == RequestType::reset) {
          backend.reset(r.session);
        } else {
          sessions.erase(r.session);
          backend.close(r.session);
        }
        reply(job.conn, ok_reply(r.id));
      }
    } catch (const std::exception& e) {
      reply(job.conn, error_reply(r.id, backend_error(e)));
    }
  }

  void run_batch(std::vector<Job>& jobs) {
    std::vector<StepInput> inputs;
    std::vector<const Job*> owners;
    for (Job& job : jobs) {
      if (std::string e = check_session(job); !e.empty()) {
        reply(job.conn, error_reply(job.request.id, e));
        continue;
      }
      inputs.push_back(StepInput{job.request.session, std::move(job.request.obs)});
      owners.push_back(&job);
    }
    if (inputs.empty()) return;
    std::vector<StepOutput> outputs;
    std::string failure;
    try {
      outputs = backend.step(inputs);
      if (outputs.size() != inputs.size())
        failure =
            strings::format("internal error: the policy answered %zu of %zu steps", outputs.size(), inputs.size());
    } catch (const std::exception& e) {
      failure = backend_error(e);
    }
    for (size_t i = 0; i < owners.size(); ++i) {
      const Job& job = *owners[i];
      if (!failure.empty())
        reply(job.conn, error_reply(job.request.id, failure));
      else if (!outputs[i].error.empty())
        reply(job.conn, error_reply(job.request.id, outputs[i].error));
      else
        reply(job.conn, step_reply(job.request.id, outputs[i]));
    }
  }

  // The queued steps that may run now (at most one per session, none behind an earlier request of
  // its session), and whether every open session has a request queued.
  std::vector<size_t> pick_batch(bool& all_pending) const {
    std::vector<size_t> picked;
    std::set<int64_t> queued;
    for (size_t i = 0; i < queue.size(); ++i) {
      const Job& job = queue[i];
      if (!job.has_session()) continue;
      const bool first = queued.insert(job.request.session).second;
      if (first && job.is_step()) picked.push_back(i);
    }
    all_pending = std::all_of(sessions.begin(), sessions.end(), [&](const auto& s) { return queued.count(s.first); });
    return picked;
  }

  void inference_loop() {
    const auto batch_wait = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double, std::milli>(std::clamp(options.batch_wait_ms, 0.0, 1e9)));
    std::unique_lock<std::mutex> lock(mutex);
    while (!stopping) {
      lock.unlock();
      const auto next_expiry = expire_idle();
      lock.lock();
      if (stopping) break;
      if (queue.empty()) {
        wake.wait_until(lock, next_expiry);
        continue;
      }
      if (!queue.front().is_step()) {
        Job job = std::move(queue.front());
        queue.pop_front();
        lock.unlock();
        handle(job);
        lock.lock();
        continue;
      }
      // A batch: wait up to batch_wait for the other open sessions' steps.
      const auto deadline = Clock::now() + batch_wait;
      std::vector<size_t> picked;
      for (;;) {
        bool all_pending = false;
        picked = pick_batch(all_pending);
        if (stopping || all_pending || Clock::now() >= deadline) break;
        wake.wait_until(lock, deadline);
      }
      if (stopping) break;
      std::vector<Job> batch;
      for (auto i = picked.rbegin(); i != picked.rend(); ++i) {
        batch.push_back(std::move(queue[*i]));
        queue.erase(queue.begin() + std::ptrdiff_t(*i));
      }
      std::reverse(batch.begin(), batch.end());
      lock.unlock();
      run_batch(batch);
      lock.lock();
    }
    lock.unlock();
    for (const auto& [s, session] : sessions) close_in_backend(s);
    sessions.clear();
  }
};

Server::Server(Backend& backend, ServerOptions options) : impl_(std::make_unique<Impl>(backend, std::move(options))) {}

Server::~Server() {
  stop();
  {
    std::unique_lock<std::mutex> lock(impl_->run_mutex);
    impl_->run_done.wait(lock, [&] { return !impl_->running; });
  }
  if (impl_->inference.joinable()) impl_->inference.join();
}

void Server::start() {
  Impl& m = *impl_;
  const std::string where = m.options.host + ":" + std::to_string(m.options.port);
  if (m.started) throw Error("serve: start() called twice");
  if (m.options.port < 0 || m.options.port > 65535) throw Error("serve: port out of range in " + where);
  try {
    m.endpoint.clear_access_channels(websocketpp::log::alevel::all);
    m.endpoint.clear_error_channels(websocketpp::log::elevel::all);
    m.endpoint.init_asio();
    m.endpoint.set_reuse_addr(true);
    m.endpoint.set_max_message_size(m.options.max_message_bytes);
    m.endpoint.set_close_handshake_timeout(1000);
    // Replies are small and come in bursts (a batch's steps): without TCP_NODELAY, Nagle's algorithm
    // holds each reply after the first until the client's delayed ACK, about 40 ms per batch.
    m.endpoint.set_tcp_post_init_handler([&m](Hdl h) {
      websocketpp::lib::error_code ec;
      auto con = m.endpoint.get_con_from_hdl(h, ec);
      asio::error_code e;
      if (!ec) con->get_raw_socket().set_option(asio::ip::tcp::no_delay(true), e);
    });
    m.endpoint.set_open_handler([&m](Hdl h) { m.on_open(h); });
    m.endpoint.set_close_handler([&m](Hdl h) { m.on_gone(h); });
    m.endpoint.set_fail_handler([&m](Hdl h) { m.on_gone(h); });
    m.endpoint.set_message_handler([&m](Hdl h, Endpoint::message_ptr msg) { m.on_message(h, std::move(msg)); });
  } catch (const std::exception& e) {
    throw Error("serve: cannot set up the server on " + where + ": " + e.what());
  }
  websocketpp::lib::error_code ec;
  m.endpoint.listen(m.options.host, std::to_string(m.options.port), ec);
  if (!ec) m.endpoint.start_accept(ec);
  if (ec) throw Error("serve: cannot listen on " + where + ": " + ec.message());
  asio::error_code aec;
  m.port = m.endpoint.get_local_endpoint(aec).port();
  m.inference = std::thread([&m] { m.inference_loop(); });
  std::lock_guard<std::mutex> lock(m.mutex);
  m.started = true;
  if (m.stopping) asio::post(m.endpoint.get_io_service(), [&m] { m.close_all(); });
}

int Server::port() const { return impl_->port; }

void Server::run() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (!m.started) throw Error("serve: run() before start()");
  }
  {
    std::lock_guard<std::mutex> lock(m.run_mutex);
    m.running = true;
  }
  // Every handler catches what it throws; this only guards the loop itself.
  for (;;) {
    try {
      m.endpoint.run();
      break;
    } catch (const std::exception& e) {
      LOTUS_LOG(error) << "serve: " << e.what();
    }
  }
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.stopping = true;
  }
  m.wake.notify_all();
  if (m.inference.joinable()) m.inference.join();
  {
    std::lock_guard<std::mutex> lock(m.run_mutex);
    m.running = false;
  }
  m.run_done.notify_all();
}

void Server::stop() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (m.stopping) return;
    m.stopping = true;
    if (m.started) asio::post(m.endpoint.get_io_service(), [&m] { m.close_all(); });
  }
  m.wake.notify_all();
}

}  // namespace lotus::serve
