// The policy server behind `lotus serve`: a websocket server speaking msgpack (docs/serve-protocol.md)
// in front of a Backend that answers one batch of observations at a time. The transport knows nothing
// of LibTorch; the policy side implements Backend.
//
//   MyBackend backend(...);
//   serve::Server server(backend, {});
//   server.start();             // binds; server.port() is known from here on
//   server.run();               // blocks until server.stop() (from another thread or a signal watcher)
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lotus/core/config.h"

namespace lotus::serve {

// An n-d array as it travels: numpy's dtype string ("|u1", "<f4", "<f8", "<i4", "<i8", "|b1"), its
// shape, and its raw little-endian C-order bytes (data.size() == itemsize x product of shape).
struct NdArray {
  std::string dtype;
  std::vector<int64_t> shape;
  std::string data;
};
using ArrayMap = std::map<std::string, NdArray>;

// One session's observation at one step.
struct StepInput {
  int64_t session = 0;
  ArrayMap obs;
};

// The policy's answer to one StepInput.
struct StepOutput {
  std::vector<double> action;  // 7 values
  int skill = -1;              // the skill chosen at this step (-1: flat policy)
  bool skill_changed = false;  // the meta-controller switched skills at this step
  std::string error;           // non-empty: the observation was refused (name the key and the expected
                               // shape); the client gets an error reply and the session stays open
};

// What the server asks of a policy. Every call comes from the server's one inference thread, never
// two at once. A lotus::Error thrown by open/reset/close/step becomes an error reply to the request(s)
// concerned (any other std::exception too); the server carries on.
class Backend {
 public:
  virtual ~Backend() = default;
  // The body of the "metadata" reply (what the policy is: run, tasks, observation keys and shapes).
  virtual config::Json metadata() const = 0;
  // Opens `session` for a task given by name or instruction; returns what the reply tells the client
  // about the task, e.g. {"name": .., "language": ..}. Throws lotus::Error for an unknown task.
  virtual config::Json open(int64_t session, const std::string& task) = 0;
  // Starts a new episode of `session` (clears its history, its current skill).
  virtual void reset(int64_t session) = 0;
  // Forgets `session` (client's close, its connection closed, idle expiry, server stop).
  virtual void close(int64_t session) = 0;
  // One step of each input; the sessions are distinct and open. One output per input, same order.
  virtual std::vector<StepOutput> step(const std::vector<StepInput>& batch) = 0;
};

struct ServerOptions {
  std::string host = "127.0.0.1";       // address to listen on (loopback unless told otherwise)
  int port = 0;                         // 0: a free port (Server::port() tells which)
  size_t max_message_bytes = 16 << 20;  // a larger request closes its connection with code 1009
  double session_timeout_s = 300;       // a session without a request for this long expires (<= 0: never)
  int max_sessions = 64;                // open sessions over all connections
  double batch_wait_ms = 5;             // how long a batch waits for more sessions' steps; it runs at once
                                        // when every open session has a request pending
};

class Server {
 public:
  Server(Backend& backend, ServerOptions options);
  // Stops the server and waits for run() and the inference thread to finish; open sessions are closed.
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and listens, starts the inference thread. Throws lotus::Error naming host:port on failure.
  void start();
  // The port listened on (after start()).
  int port() const;
  // Serves on the calling thread until stop(); then closes every connection and session and returns.
  // Called once, after start().
  void run();
  // Asks run() to return: stops accepting, closes connections (code 1001), returns at once itself.
  // Thread-safe; may be called from a signal-watching thread (not from a signal handler: it locks),
  // before or during run(), more than once.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lotus::serve
