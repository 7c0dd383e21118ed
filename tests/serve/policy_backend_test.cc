// lotus serve's policy side on a tiny trained run: the built-in simulator driven through the server
// gives the same episodes as the in-process evaluation; bad observations get errors naming the key
// and shape; sessions do not disturb each other; the Python client replays a demo and gets the
// actions the policy gives in process.
#include "lotus/serve/policy_backend.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <thread>

#include "lotus/core/files.h"
#include "lotus/eval/evaluation.h"
#include "lotus/lifelong/algorithm.h"
#include "lotus/serve/protocol.h"
#include "lotus/serve/server.h"
#include "lotus/sim/env.h"
#include "lotus/sim/task.h"
#include "support/test_support.h"
#include "ws_test_client.h"

namespace lotus::serve {
namespace {

namespace fs = std::filesystem;
using config::Json;

// One tiny LOTUS run (one stage of two tasks), trained once for every test here.
class Served : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new lotus::test::TempDir();
    run_ = dir_->path() / "run";
    auto r = lotus::test::run_lotus({"run", "--preset", "tiny", "--suite", "tabletop-goal", "--algo", "lotus", "--out",
                                     run_.string(), "--set", "data.dir=" + std::string(LOTUS_TEST_DATA_DIR), "--set",
                                     "lifelong.num_tasks=2", "--no-report", "--quiet"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static LotusConfig run_config() {
    LotusConfig cfg;
    config::load(config::read_json_file(run_ / "config.json"), cfg);
    return cfg;
  }
  static lotus::test::TempDir* dir_;
  static fs::path run_;
};
lotus::test::TempDir* Served::dir_ = nullptr;
fs::path Served::run_;

// A server with a PolicyBackend on a free port, running on its own thread.
struct Running {
  Running(const PolicyBackendOptions& bo, ServerOptions so) : backend(bo), server(backend, so) {
    server.start();
    thread = std::thread([this] { server.run(); });
  }
  ~Running() {
    server.stop();
    thread.join();
  }
  PolicyBackend backend;
  Server server;
  std::thread thread;
};

template <class C>
NdArray vector_array(const C& v) {
  std::vector<double> d(v.begin(), v.end());
  NdArray a{"<f8", {static_cast<int64_t>(d.size())}, std::string(d.size() * sizeof(double), '\0')};
  std::memcpy(a.data.data(), d.data(), a.data.size());
  return a;
}

// An observation as a client sends it: the keys the server's metadata lists.
Json encode_observation(const sim::Observation& o, const Json& keys) {
  std::vector<policy::ObservationKey> k;
  for (auto it = keys.begin(); it != keys.end(); ++it) k.push_back({it.key(), {}, ""});
  Json out = Json::object();
  for (const auto& [name, a] : serve::encode_observation(o, k)) out[name] = array_to_json(a);
  return out;
}

std::vector<double> action_of(const Json& reply) {
  const NdArray a = array_from_json(reply.at("action"), "action");
  std::vector<double> v(a.data.size() / sizeof(double));
  std::memcpy(v.data(), a.data.data(), a.data.size());
  return v;
}

// A RolloutPolicy whose every environment is one session of a lotus serve server: the built-in
// evaluation loop drives the served policy exactly as it drives an in-process one.
class RemotePolicy : public policy::RolloutPolicy {
 public:
  explicit RemotePolicy(int port) : c_(port) {
    Json m = c_.call({{"type", "metadata"}, {"id", 0}});
    keys_json_ = m.at("metadata").at("observation");
    for (auto it = keys_json_.begin(); it != keys_json_.end(); ++it)
      keys_.push_back({it.key(), it.value().at("shape").get<std::vector<int64_t>>(), it.value().at("dtype")});
  }
  void reset(int n) override {
    for (int64_t s : sessions_) c_.call({{"type", "close"}, {"id", 0}, {"session", s}});
    sessions_.clear();
    skills_.assign(static_cast<size_t>(n), -1);
    for (int e = 0; e < n; ++e) {
      Json r = c_.call({{"type", "start"}, {"id", e}, {"task", task_}});
      EXPECT_EQ(r.at("ok"), true) << r.dump();
      sessions_.push_back(r.at("session").get<int64_t>());
    }
  }
  void reset_env(int e) override { c_.call({{"type", "reset"}, {"id", 0}, {"session", sessions_.at(size_t(e))}}); }
  std::vector<policy::Action> act_some(const std::vector<int>& envs, const std::vector<sim::Observation>& obs,
                                       const std::vector<std::string>&) override {
    // Every env's step is sent before any reply is read: the server batches them.
    for (size_t i = 0; i < envs.size(); ++i)
      c_.send({{"type", "step"},
               {"id", envs[i]},
               {"session", sessions_.at(size_t(envs[i]))},
               {"obs", encode_observation(obs[i], keys_json_)}});
    std::vector<policy::Action> out(envs.size());
    for (size_t n = 0; n < envs.size(); ++n) {
      Json r = c_.receive();
      EXPECT_EQ(r.value("ok", false), true) << r.dump();
      const int e = r.at("id").get<int>();
      const size_t i = static_cast<size_t>(std::find(envs.begin(), envs.end(), e) - envs.begin());
      const auto a = action_of(r);
      std::copy(a.begin(), a.end(), out.at(i).begin());
      skills_.at(size_t(e)) = r.at("skill").get<int>();
    }
    return out;
  }
  std::vector<int> current_skills() const override { return skills_; }
  int num_envs() const override { return static_cast<int>(sessions_.size()); }
  std::vector<policy::ObservationKey> observation_keys() const override { return keys_; }
  std::string task_;

 private:
  test::Connection c_;
  Json keys_json_;
  std::vector<policy::ObservationKey> keys_;
  std::vector<int64_t> sessions_;
  std::vector<int> skills_;
};

TEST_F(Served, SameEpisodesAsInProcess) {
  const LotusConfig cfg = run_config();
  const sim::Task& task = sim::get_task("tabletop-goal", "0");
  const fs::path stage = run_ / "stage_0";
  const uint64_t seed = 12345;
  eval::EvaluationOptions eo;
  eo.episodes = 4;
  eo.horizon = 30;
  auto local = lifelong::make_algorithm("lotus", cfg)->policy(stage, seed);
  const eval::TaskEvaluation want = eval::evaluate_task(*local, task, cfg, eo);

  PolicyBackendOptions bo;
  bo.run = run_;
  bo.max_sessions = 8;
  bo.seed = seed;
  ServerOptions so;
  so.batch_wait_ms = 10000;  // a batch waits for every open session, as the in-process batch holds every env
  so.session_timeout_s = 0;
  Running server(bo, so);
  RemotePolicy remote(server.server.port());
  remote.task_ = task.name;
  const eval::TaskEvaluation got = eval::evaluate_task(remote, task, cfg, eo);
  ASSERT_EQ(got.episodes.size(), want.episodes.size());
  EXPECT_EQ(got.success_rate, want.success_rate);
  for (size_t i = 0; i < want.episodes.size(); ++i) {
    EXPECT_EQ(got.episodes[i].success, want.episodes[i].success) << i;
    EXPECT_EQ(got.episodes[i].steps, want.episodes[i].steps) << i;
    EXPECT_EQ(got.episodes[i].skills, want.episodes[i].skills) << i;
  }
  EXPECT_EQ(got.env_steps, want.env_steps);
}

TEST_F(Served, BadObservationsAndSessions) {
  PolicyBackendOptions bo;
  bo.run = run_;
  bo.max_sessions = 2;
  Running server(bo, {});
  test::Connection c(server.server.port());
  Json meta = c.call({{"type", "metadata"}, {"id", 1}}).at("metadata");
  EXPECT_EQ(meta["stage"], 0);
  EXPECT_EQ(meta["algo"], "lotus");
  EXPECT_EQ(meta["tasks"].size(), 2u);
  EXPECT_EQ(meta["action"]["shape"], Json::parse("[7]"));
  const Json keys = meta.at("observation");
  ASSERT_TRUE(keys.contains("joint_states")) << keys.dump();

  // Unknown task, a task by its instruction.
  Json r = c.call({{"type", "start"}, {"id", 2}, {"task", "open_the_midle_drawer_of_the_cabinet"}});
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("did you mean"), std::string::npos) << r.dump();
  const sim::Task& t0 = sim::get_task("tabletop-goal", "0");
  r = c.call({{"type", "start"}, {"id", 3}, {"task", t0.language}});
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["task"]["name"], t0.name);
  const int64_t s = r["session"].get<int64_t>();

  sim::Env env(t0, run_config().sim);
  const sim::Observation o = env.reset(0);
  const Json good = encode_observation(o, keys);
  auto step = [&](const Json& obs) { return c.call({{"type", "step"}, {"id", 4}, {"session", s}, {"obs", obs}}); };
  auto expect_error = [&](Json obs, const std::string& what) {
    Json e = step(obs);
    EXPECT_EQ(e["ok"], false) << e.dump();
    EXPECT_NE(e.value("error", "").find(what), std::string::npos) << e.dump();
  };
  Json missing = good;
  missing.erase("joint_states");
  const std::string js_shape = "joint_states (" + std::to_string(keys["joint_states"]["shape"][0].get<int>()) + ")";
  expect_error(missing, "lacks " + js_shape + " float64");
  Json wrong_shape = good;
  wrong_shape["joint_states"] = array_to_json(vector_array(std::vector<double>{1, 2}));
  expect_error(wrong_shape, "has shape (2), expected " + js_shape);
  Json wrong_dtype = good;
  wrong_dtype["joint_states"] = array_to_json(NdArray{"<i4", {1}, std::string(4, '\0')});
  expect_error(wrong_dtype, "is dtype <i4");
  Json nan = good;
  std::vector<double> q(o.joint_states.begin(), o.joint_states.end());
  q[0] = std::nan("");
  nan["joint_states"] = array_to_json(vector_array(q));
  expect_error(nan, "NaN");
  // The session survives all of that, and a good observation (batch dimension of 1 allowed) works.
  Json batched = good;
  NdArray j = array_from_json(good["joint_states"], "joint_states");
  j.shape.insert(j.shape.begin(), 1);
  batched["joint_states"] = array_to_json(j);
  Json ok = step(batched);
  ASSERT_EQ(ok["ok"], true) << ok.dump();
  EXPECT_EQ(action_of(ok).size(), 7u);
  EXPECT_EQ(ok["skill_changed"], true);  // the first step chooses a skill
  EXPECT_GE(ok["skill"].get<int>(), 0);

  // All sessions in use.
  EXPECT_EQ(c.call({{"type", "start"}, {"id", 5}, {"task", t0.name}})["ok"], true);
  r = c.call({{"type", "start"}, {"id", 6}, {"task", t0.name}});
  EXPECT_EQ(r["ok"], false);
}

// The same observation sequence gives the same actions whether the session runs alone or beside
// another session stepping another task at the same time (deterministic readout: with sampling the
// sessions share one random stream, as an in-process batch of envs does).
TEST_F(Served, SessionsDoNotDisturbEachOther) {
  const LotusConfig cfg = run_config();
  const sim::Task& t0 = sim::get_task("tabletop-goal", "0");
  const sim::Task& t1 = sim::get_task("tabletop-goal", "1");
  sim::Env e0(t0, cfg.sim), e1(t1, cfg.sim);
  std::vector<sim::Observation> seq0, seq1;
  seq0.push_back(e0.reset(0));
  seq1.push_back(e1.reset(1));
  const policy::Action still{};
  for (int t = 0; t < 8; ++t) {
    sim::Observation o0, o1;
    e0.step(still, &o0);
    e1.step(still, &o1);
    seq0.push_back(o0);
    seq1.push_back(o1);
  }
  PolicyBackendOptions bo;
  bo.run = run_;
  bo.max_sessions = 4;
  bo.seed = 7;
  bo.deterministic = true;
  Running server(bo, {});
  test::Connection a(server.server.port()), b(server.server.port());
  const Json keys = a.call({{"type", "metadata"}, {"id", 0}})["metadata"]["observation"];
  auto start = [&](test::Connection& c, const std::string& task) {
    return c.call({{"type", "start"}, {"id", 0}, {"task", task}})["session"].get<int64_t>();
  };
  auto step = [&](test::Connection& c, int64_t s, const sim::Observation& o) {
    c.send({{"type", "step"}, {"id", 0}, {"session", s}, {"obs", encode_observation(o, keys)}});
  };
  // Alone.
  std::vector<std::vector<double>> alone;
  const int64_t sa = start(a, t0.name);
  for (const auto& o : seq0) {
    step(a, sa, o);
    alone.push_back(action_of(a.receive()));
  }
  a.call({{"type", "reset"}, {"id", 0}, {"session", sa}});
  // Beside a session of the other task on another connection, their steps interleaved.
  const int64_t sb = start(b, t1.name);
  for (size_t t = 0; t < seq0.size(); ++t) {
    step(b, sb, seq1[t]);
    step(a, sa, seq0[t]);
    const auto got = action_of(a.receive());
    EXPECT_EQ(b.receive()["ok"], true);
    for (size_t k = 0; k < 7; ++k) EXPECT_NEAR(got[k], alone[t][k], 1e-5) << "step " << t << " component " << k;
  }
}

TEST_F(Served, PythonClientReplaysADemo) {
  if (lotus::test::run_shell("/usr/bin/python3 -c 'import websockets, msgpack, numpy, h5py'").exit_code != 0)
    GTEST_SKIP() << "python3-websockets, -msgpack, -numpy or -h5py missing (scripts/bootstrap --test)";
  const LotusConfig cfg = run_config();
  const sim::Task& t0 = sim::get_task("tabletop-goal", "0");
  const fs::path dataset = fs::path(LOTUS_TEST_DATA_DIR) /
                           ("tabletop-goal-" + std::to_string(cfg.sim.image_size) + "px") / (t0.name + "_demo.hdf5");
  ASSERT_TRUE(fs::exists(dataset)) << dataset;
  PolicyBackendOptions bo;
  bo.run = run_;
  bo.max_sessions = 2;
  bo.seed = 3;
  // In process (through lotus serve --replay, the command a user checks a client with).
  auto rep = lotus::test::run_lotus(
      {"serve", run_.string(), "--replay", dataset.string(), "--demo", "1", "--sample-seed", "3", "--quiet"});
  ASSERT_EQ(rep.exit_code, 0) << rep.err;
  const fs::path expected = dir_->path() / "expected.json";
  files::write_text_atomic(expected, rep.out);
  EXPECT_GT(Json::parse(rep.out)["actions"].size(), 10u);
  Running server(bo, {});
  const std::string script = (lotus::test::source_dir() / "tests" / "serve" / "replay_test.py").string();
  auto r = lotus::test::run_shell("/usr/bin/python3 " + script +
                                  " --url ws://127.0.0.1:" + std::to_string(server.server.port()) + " --dataset " +
                                  dataset.string() + " --demo 1 --expected " + expected.string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("matched"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace lotus::serve
