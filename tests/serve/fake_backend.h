// A serve::Backend with deterministic answers that records what it was asked: the policy of
// server_test.cc and of fake_server.cc (which client_test.py talks to).
//
// step() answers, for obs "image" (any dtype, optional) and "state" (any dtype, required):
//   action = {sum(image), sum((i+1) * image[i]), sum(state), sum((i+1) * state[i]), session,
//             steps since open/reset, number of obs keys}
//   skill = steps % 3, skill_changed = steps % 3 == 0
// An obs without "state" gets StepOutput::error; an obs with key "throw" makes step() throw.
// open("unknown") throws lotus::Error.
#pragma once

#include <cstring>
#include <map>
#include <mutex>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/serve/server.h"

namespace lotus::serve::test {

// The elements of an array as doubles (the dtypes numpy sends from a little-endian machine).
inline std::vector<double> values(const NdArray& a) {
  std::vector<double> out;
  auto read = [&](auto zero) {
    using T = decltype(zero);
    for (size_t i = 0; i + sizeof(T) <= a.data.size(); i += sizeof(T)) {
      T v;
      std::memcpy(&v, a.data.data() + i, sizeof(T));
      out.push_back(double(v));
    }
  };
  if (a.dtype == "|u1" || a.dtype == "|b1")
    read(uint8_t{});
  else if (a.dtype == "|i1")
    read(int8_t{});
  else if (a.dtype == "<i4")
    read(int32_t{});
  else if (a.dtype == "<i8")
    read(int64_t{});
  else if (a.dtype == "<f4")
    read(float{});
  else if (a.dtype == "<f8")
    read(double{});
  else
    throw Error("fake backend: dtype " + a.dtype + " not read");
  return out;
}

class FakeBackend : public Backend {
 public:
  config::Json metadata() const override { return {{"name", "fake"}, {"action_dim", 7}, {"obs", {"image", "state"}}}; }

  config::Json open(int64_t session, const std::string& task) override {
    if (task == "unknown") throw Error("unknown task 'unknown' (the fake knows every other name)");
    std::lock_guard<std::mutex> lock(mutex_);
    steps_[session] = 0;
    return {{"name", task}, {"language", "do " + task}};
  }

  void reset(int64_t session) override {
    std::lock_guard<std::mutex> lock(mutex_);
    steps_[session] = 0;
  }

  void close(int64_t session) override {
    std::lock_guard<std::mutex> lock(mutex_);
    steps_.erase(session);
    closed_.push_back(session);
  }

  std::vector<StepOutput> step(const std::vector<StepInput>& batch) override {
    std::lock_guard<std::mutex> lock(mutex_);
    batch_sizes_.push_back(batch.size());
    std::vector<StepOutput> out;
    for (const StepInput& in : batch) {
      if (in.obs.count("throw")) throw Error("fake policy: asked to throw");
      StepOutput o;
      auto state = in.obs.find("state");
      if (state == in.obs.end()) {
        o.error = "obs 'state' missing (expected a vector)";
        out.push_back(o);
        continue;
      }
      const auto image = in.obs.count("image") ? values(in.obs.at("image")) : std::vector<double>{};
      const auto s = values(state->second);
      const int n = steps_[in.session]++;
      o.action = {sum(image, false),  sum(image, true), sum(s, false),        sum(s, true),
                  double(in.session), double(n),        double(in.obs.size())};
      o.skill = n % 3;
      o.skill_changed = n % 3 == 0;
      out.push_back(o);
    }
    return out;
  }

  std::vector<size_t> batch_sizes() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return batch_sizes_;
  }
  std::vector<int64_t> closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }

 private:
  static double sum(const std::vector<double>& v, bool weighted) {
    double s = 0;
    for (size_t i = 0; i < v.size(); ++i) s += weighted ? double(i + 1) * v[i] : v[i];
    return s;
  }

  mutable std::mutex mutex_;
  std::map<int64_t, int> steps_;  // steps since open or reset
  std::vector<size_t> batch_sizes_;
  std::vector<int64_t> closed_;
};

}  // namespace lotus::serve::test
