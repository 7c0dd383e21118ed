// In-process side of bench/serve_bench.py: the time one batched step of B sessions takes when the
// policy of a run is called directly (serve::PolicyBackend::step, the same call lotus serve makes,
// observations already decoded into arrays), for each B. JSON on stdout:
//   {"run": .., "results": [{"sessions": B, "seconds": [per-repeat median seconds per batch]}]}
//
//   serve_bench --run DIR [--sessions 1,20] [--steps 100] [--repeats 5]
#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/runtime.h"
#include "lotus/core/strings.h"
#include "lotus/serve/policy_backend.h"
#include "lotus/sim/env.h"
#include "lotus/sim/task.h"

using namespace lotus;

int main(int argc, char** argv) {
  try {
    std::string run;
    std::vector<int> sessions{1, 20};
    int steps = 100, repeats = 5;
    for (int i = 1; i < argc; ++i) {
      const std::string k = argv[i];
      if (i + 1 >= argc) throw Error(k + " needs a value");
      const std::string v = argv[++i];
      if (k == "--run")
        run = v;
      else if (k == "--sessions") {
        sessions.clear();
        for (const auto& s : strings::split(v, ',')) sessions.push_back(std::stoi(s));
      } else if (k == "--steps")
        steps = std::stoi(v);
      else if (k == "--repeats")
        repeats = std::stoi(v);
      else
        throw Error("unknown option " + k + " (see bench/serve_bench.cc)");
    }
    if (run.empty()) throw Error("--run DIR is needed");
    const int most = *std::max_element(sessions.begin(), sessions.end());
    serve::PolicyBackendOptions bo;
    bo.run = run;
    bo.max_sessions = most;
    runtime::init();
    serve::PolicyBackend backend(bo);
    const config::Json meta = backend.metadata();
    const std::string task = meta["tasks"][0]["name"].get<std::string>();
    // The observation of the task's first initial state, as a client would send it.
    sim::SimConfig sc = backend.config().sim;
    sc.render = backend.config().policy.modality != policy::Modality::state;
    sim::Env env(sim::get_task(meta["suite"].get<std::string>(), task), sc);
    const serve::ArrayMap obs = serve::encode_observation(env.reset(0), backend.observation_keys());
    config::Json results = config::Json::array();
    for (int b : sessions) {
      std::vector<serve::StepInput> batch;
      for (int s = 0; s < b; ++s) {
        backend.open(s + 1, task);
        batch.push_back({s + 1, obs});
      }
      std::vector<double> medians;
      for (int r = 0; r < repeats; ++r) {
        std::vector<double> t;
        for (int i = 0; i < steps; ++i) {
          const auto t0 = std::chrono::steady_clock::now();
          const auto out = backend.step(batch);
          t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          if (!out.front().error.empty()) throw Error(out.front().error);
        }
        std::sort(t.begin(), t.end());
        medians.push_back(t[t.size() / 2]);
      }
      for (int s = 0; s < b; ++s) backend.close(s + 1);
      results.push_back({{"sessions", b}, {"seconds", medians}});
    }
    std::cout << config::Json({{"run", run}, {"results", results}}).dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "serve_bench: " << e.what() << "\n";
    return 1;
  }
}
