// lotus serve RUN [--stage N] [--host H] [--port P]: the policy a run learned, served over a
// websocket (docs/serve-protocol.md) to LIBERO's simulator, a real robot or any client; or, with
// --replay FILE --demo I, the actions it gives in process on one demo's frames (JSON on stdout).
#include <signal.h>

#include <atomic>
#include <iostream>
#include <thread>

#include "command.h"
#include "lotus/core/error.h"
#include "lotus/core/log.h"
#include "lotus/serve/policy_backend.h"
#include "lotus/serve/server.h"

namespace lotus::app {
namespace {

struct ServeArgs {
  std::string run, host = "127.0.0.1", replay, task;
  int stage = -1, port = 8765, max_sessions = 64, demo = 0;
  double session_timeout = 300, batch_wait_ms = 5, max_message_mib = 16;
  uint64_t sample_seed = 1;
  bool deterministic = false;
};

void serve(const ServeArgs& a) {
  // SIGINT / SIGTERM are taken by a watcher thread (stop() may not run in a signal handler); every
  // thread started from here on inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  serve::PolicyBackendOptions bo;
  bo.run = a.run;
  bo.stage = a.stage;
  bo.max_sessions = a.max_sessions;
  bo.seed = a.sample_seed;
  bo.deterministic = a.deterministic;
  serve::PolicyBackend backend(bo);
  if (!a.replay.empty()) {
    std::cout << serve::replay_demo(backend, a.replay, a.demo, a.task).dump() << "\n";
    return;
  }
  serve::ServerOptions so;
  so.host = a.host;
  so.port = a.port;
  so.max_sessions = a.max_sessions;
  so.session_timeout_s = a.session_timeout;
  so.batch_wait_ms = a.batch_wait_ms;
  so.max_message_bytes = static_cast<size_t>(a.max_message_mib * 1024 * 1024);
  serve::Server server(backend, so);
  server.start();
  const config::Json meta = backend.metadata();
  LOTUS_LOG(info) << "serving " << a.run << " after stage " << backend.stage() << " ("
                  << meta["algo"].get<std::string>() << ", " << meta["tasks"].size() << " tasks)";
  // The address on stdout, one line, for scripts that start the server and read where it listens.
  std::cout << "ws://" << a.host << ":" << server.port() << std::endl;
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    const timespec tick{0, 200 * 1000 * 1000};
    while (!done)
      if (sigtimedwait(&signals, nullptr, &tick) > 0) break;
    server.stop();
  });
  server.run();
  done = true;
  watcher.join();
  LOTUS_LOG(info) << "server stopped";
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto a = std::make_shared<ServeArgs>();
  sub.add_option("run", a->run, "the run folder (lotus run)")->required()->check(CLI::ExistingDirectory);
  sub.add_option("--stage", a->stage, "serve the policy after this stage (default: the last trained one)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--host", a->host, "address to listen on (default 127.0.0.1: this machine only)");
  sub.add_option("--port", a->port, "port (0: a free one; the address is printed on stdout)")
      ->check(CLI::Range(0, 65535));
  sub.add_option("--max-sessions", a->max_sessions, "sessions open at once (each an environment of the batched policy)")
      ->check(CLI::Range(1, 4096));
  sub.add_option("--session-timeout", a->session_timeout, "seconds before an idle session expires (0: never)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--batch-wait-ms", a->batch_wait_ms,
                 "how long a step waits for other sessions' steps to share its forward pass")
      ->check(CLI::Range(0.0, 10000.0));
  sub.add_option("--max-message-mib", a->max_message_mib, "largest request accepted (MiB)")
      ->check(CLI::Range(0.01, 1024.0));
  sub.add_option("--sample-seed", a->sample_seed, "seed of the policy's sampling (GMM actions, the prior's z)");
  sub.add_flag("--deterministic", a->deterministic,
               "the mixture's most likely mode and the prior's mean z instead of samples: every session's actions "
               "then depend on its own observations only");
  sub.add_option("--replay", a->replay,
                 "instead of serving: print the actions the policy gives in process on every frame of a demo of "
                 "this dataset file (JSON), to check a client against")
      ->check(CLI::ExistingFile);
  sub.add_option("--demo", a->demo, "--replay: the demo index i of data/demo_i")->check(CLI::NonNegativeNumber);
  sub.add_option("--task", a->task, "--replay: the task (name or instruction; default: the file's task)");
  sub.callback([=] {
    prepare(*common);
    serve(*a);
  });
}

Registrar reg{{"serve", "serve a run's policy over a websocket (LIBERO's simulator, a real robot, any client)", setup}};

}  // namespace
}  // namespace lotus::app
