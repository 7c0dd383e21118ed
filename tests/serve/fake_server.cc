// `lotus serve` with the fake policy of fake_backend.h, for client_test.py: prints the port it listens
// on (a free one on 127.0.0.1) as one line on stdout, then serves until stdin closes or SIGTERM/SIGINT.
//   fake_server [max_sessions]
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <thread>

#include "fake_backend.h"
#include "lotus/serve/server.h"

int main(int argc, char** argv) {
  // Block the signals in every thread; the watcher below takes them with sigtimedwait.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  lotus::serve::ServerOptions options;
  if (argc > 1) options.max_sessions = std::atoi(argv[1]);
  lotus::serve::test::FakeBackend backend;
  lotus::serve::Server server(backend, options);
  try {
    server.start();
  } catch (const std::exception& e) {
    std::cerr << "fake_server: " << e.what() << "\n";
    return 1;
  }
  std::cout << server.port() << std::endl;

  std::atomic<bool> done{false};
  std::thread watcher([&] {
    const timespec tick{0, 100 * 1000 * 1000};
    pollfd in{STDIN_FILENO, POLLIN, 0};
    char buf[256];
    while (!done) {
      if (sigtimedwait(&signals, nullptr, &tick) > 0) break;
      // stdin readable: data (ignored) or end of file, the parent gone.
      if (poll(&in, 1, 0) > 0 && (in.revents & (POLLHUP | POLLERR) || read(STDIN_FILENO, buf, sizeof buf) <= 0)) break;
    }
    server.stop();
  });
  server.run();
  done = true;
  watcher.join();
  return 0;
}
