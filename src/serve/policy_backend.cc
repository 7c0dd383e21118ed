#include "lotus/serve/policy_backend.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/lifelong/algorithm.h"
#include "lotus/lifelong/plan.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/serve/protocol.h"
#include "lotus/skills/skill_library.h"

namespace lotus::serve {

namespace fs = std::filesystem;

namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::vector<std::string> parts;
  for (int64_t d : shape) parts.push_back(d < 0 ? "any" : std::to_string(d));
  return "(" + strings::join(parts, ", ") + ")";
}

// The shape matches the expected one (-1 = any size), optionally with a leading batch dimension of 1.
bool shape_fits(std::vector<int64_t> got, const std::vector<int64_t>& want) {
  if (got.size() == want.size() + 1 && got.front() == 1) got.erase(got.begin());
  if (got.size() != want.size()) return false;
  for (size_t i = 0; i < got.size(); ++i)
    if (want[i] >= 0 && got[i] != want[i]) return false;
  return true;
}

std::vector<double> doubles(const NdArray& a) {
  const size_t n = a.data.size() / dtype_itemsize(a.dtype);
  std::vector<double> out(n);
  if (a.dtype == "<f8") {
    std::memcpy(out.data(), a.data.data(), n * sizeof(double));
  } else {
    std::vector<float> f(n);
    std::memcpy(f.data(), a.data.data(), n * sizeof(float));
    std::copy(f.begin(), f.end(), out.begin());
  }
  return out;
}

}  // namespace

PolicyBackend::PolicyBackend(const PolicyBackendOptions& options) : opt_(options) {
  const fs::path& run = opt_.run;
  if (!fs::exists(run / "config.json") || !fs::exists(run / "plan.json"))
    throw Error(run.string() + ": not a lotus run folder (no config.json and plan.json)");
  config::load(config::read_json_file(run / "config.json"), cfg_);
  if (opt_.deterministic) {
    cfg_.policy.gmm.eval = "mode";
    cfg_.meta.latent_eval = "mean";
  }
  plan_ = lifelong::PlanFile::read(run);
  lifelong::RunState state(run);
  if (opt_.stage < 0) {
    stage_ = lifelong::last_trained_stage(state);
    if (stage_ < 0) throw Error(run.string() + ": no stage is trained yet (lotus run trains them)");
  } else {
    stage_ = opt_.stage;
    if (stage_ >= plan_.num_stages())
      throw Error(
          strings::format("%s: --stage %d, but the run has stages 0..%d", run.c_str(), stage_, plan_.num_stages() - 1));
    if (!state.done(lifelong::unit_name(stage_, "train")))
      throw Error(strings::format("%s: stage %d is not trained yet", run.c_str(), stage_));
  }
  if (opt_.max_sessions < 1) throw Error("serve: max_sessions must be at least 1");
  const fs::path dir = lifelong::stage_dir(run, stage_);
  if (plan_.hierarchical) num_skills_ = skills::SkillLibrary::load(dir / "library.h5").num_skills();
  policy_ = lifelong::make_algorithm(plan_.algo, cfg_)->policy(dir, opt_.seed);
  policy_->reset(opt_.max_sessions);
  keys_ = policy_->observation_keys();
  for (int s = opt_.max_sessions - 1; s >= 0; --s) free_slots_.push_back(s);
}

PolicyBackend::~PolicyBackend() = default;

config::Json PolicyBackend::metadata() const {
  config::Json obs = config::Json::object();
  for (const auto& k : keys_) obs[k.name] = {{"shape", k.shape}, {"dtype", k.dtype}};
  config::Json tasks = config::Json::array();
  for (const auto& t : plan_.tasks)
    if (t.stage <= stage_) tasks.push_back({{"name", t.name}, {"language", t.language}, {"stage", t.stage}});
  return {
      {"run", fs::absolute(opt_.run).string()},
      {"stage", stage_},
      {"suite", plan_.suite},
      {"algo", plan_.algo},
      {"hierarchical", plan_.hierarchical},
      {"num_skills", num_skills_},
      {"modality", to_string(cfg_.policy.modality)},
      {"sampling", opt_.deterministic ? "deterministic (the mixture's most likely mode, the prior's mean)"
                                      : "GMM actions sampled, z sampled from the prior (one stream for all sessions)"},
      {"observation", obs},
      {"image_convention",
       "opengl: rows bottom-up, as LIBERO's datasets store frames and its environments return them (no flip)"},
      {"action",
       {{"shape", {kActionDim}},
        {"dtype", "float64"},
        {"range", {-1.0, 1.0}},
        {"convention", "LIBERO's OSC_POSE delta: 3 position, 3 axis-angle rotation, gripper (-1 open, +1 close)"}}},
      {"tasks", tasks},
      {"max_sessions", opt_.max_sessions}};
}

config::Json PolicyBackend::open(int64_t session, const std::string& task) {
  const int j = plan_.find_task(task);
  const lifelong::PlanFile::Task* found = j >= 0 ? &plan_.tasks[static_cast<size_t>(j)] : nullptr;
  if (!found) {
    std::vector<std::string> names;
    for (const auto& t : plan_.tasks) names.push_back(t.name);
    const std::string near = strings::closest(task, names);
    throw Error("no task '" + task + "' in this run" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                "; give a task's name or instruction (metadata lists them)");
  }
  if (found->stage > stage_)
    throw Error(strings::format("task %s is learned in stage %d, after the served stage %d (lotus serve --stage)",
                                found->name.c_str(), found->stage, stage_));
  if (free_slots_.empty()) throw Error(strings::format("all %d sessions of the policy are in use", opt_.max_sessions));
  Session s;
  s.slot = free_slots_.back();
  free_slots_.pop_back();
  s.task = found;
  policy_->reset_env(s.slot);
  sessions_[session] = s;
  return {{"name", found->name}, {"language", found->language}, {"stage", found->stage}};
}

void PolicyBackend::reset(int64_t session) {
  auto it = sessions_.find(session);
  if (it == sessions_.end()) throw Error("no session " + std::to_string(session));
  policy_->reset_env(it->second.slot);
  it->second.skill = -1;
}

void PolicyBackend::close(int64_t session) {
  auto it = sessions_.find(session);
  if (it == sessions_.end()) return;
  free_slots_.push_back(it->second.slot);
  sessions_.erase(it);
}

std::string PolicyBackend::decode(const ArrayMap& obs, sim::Observation& o) const {
  for (const auto& k : keys_) {
    auto it = obs.find(k.name);
    const std::string want = k.name + " " + shape_text(k.shape) + " " + k.dtype;
    if (it == obs.end()) return "observation lacks " + want;
    const NdArray& a = it->second;
    const bool image = k.dtype == "uint8";
    if (image ? a.dtype != "|u1" : a.dtype != "<f8" && a.dtype != "<f4")
      return "observation " + k.name + " is dtype " + a.dtype + ", expected " + want;
    if (!shape_fits(a.shape, k.shape))
      return "observation " + k.name + " has shape " + shape_text(a.shape) + ", expected " + want;
    if (image) {
      const auto& s = a.shape;
      const int64_t h = s[s.size() - 3], w = s[s.size() - 2];
      if (h != w)
        return "observation " + k.name + " is " + std::to_string(h) + "x" + std::to_string(w) +
               ", expected square frames";
      if (o.image_size != 0 && o.image_size != h) return "observation " + k.name + ": both cameras must have one size";
      o.image_size = static_cast<int>(h);
      (k.name == data::kAgentview ? o.agentview : o.eye_in_hand).assign(a.data.begin(), a.data.end());
      continue;
    }
    const std::vector<double> v = doubles(a);
    for (double x : v)
      if (!std::isfinite(x)) return "observation " + k.name + " holds a NaN or infinity";
    if (!sim::set_lowdim(o, k.name, v)) return "observation key " + k.name + " is not supported by the server";
  }
  return "";
}

ArrayMap encode_observation(const sim::Observation& o, const std::vector<policy::ObservationKey>& keys) {
  auto vec = [](const double* v, size_t n) {
    NdArray a{"<f8", {static_cast<int64_t>(n)}, std::string(n * sizeof(double), '\0')};
    std::memcpy(a.data.data(), v, a.data.size());
    return a;
  };
  auto image = [&](const std::vector<uint8_t>& px) {
    return NdArray{"|u1", {o.image_size, o.image_size, 3}, std::string(px.begin(), px.end())};
  };
  ArrayMap out;
  for (const auto& k : keys) {
    const std::string& n = k.name;
    size_t count = 0;
    if (n == data::kAgentview)
      out[n] = image(o.agentview);
    else if (n == data::kEyeInHand)
      out[n] = image(o.eye_in_hand);
    else if (const double* v = sim::lowdim_values(o, n, &count))
      out[n] = vec(v, count);
    else
      throw Error("encode_observation: sim::Observation has no key " + n);
  }
  return out;
}

config::Json replay_demo(PolicyBackend& backend, const fs::path& dataset, int demo, const std::string& task) {
  data::DatasetReader reader(dataset);
  int k = -1;
  for (int i = 0; i < reader.num_demos(); ++i)
    if (reader.demo_index(i) == demo) k = i;
  if (k < 0) throw Error(dataset.string() + ": has no data/demo_" + std::to_string(demo));
  const std::string name = task.empty() ? reader.info().task : task;
  const int64_t session = -1;  // the server numbers its sessions from 1
  backend.open(session, name);
  const int64_t frames = reader.demo_length(k);
  std::map<std::string, data::ArrayF64> lowdim;
  std::map<std::string, data::ArrayU8> images;
  for (const auto& key : backend.observation_keys()) {
    if (key.dtype == "uint8")
      images[key.name] = reader.read_images(k, key.name, 0, frames, data::ImageOrder::stored);
    else
      lowdim[key.name] = reader.read_lowdim(k, key.name);
  }
  config::Json actions = config::Json::array(), skills = config::Json::array();
  try {
    for (int64_t t = 0; t < frames; ++t) {
      sim::Observation o;
      for (const auto& [key, a] : images) {
        const size_t frame = static_cast<size_t>(a.dim(1) * a.dim(2) * 3);
        o.image_size = static_cast<int>(a.dim(1));
        (key == data::kAgentview ? o.agentview : o.eye_in_hand)
            .assign(a.data.begin() + static_cast<int64_t>(frame) * t,
                    a.data.begin() + static_cast<int64_t>(frame) * (t + 1));
      }
      for (const auto& [key, a] : lowdim)
        sim::set_lowdim(o, key, std::vector<double>(a.row(t), a.row(t) + a.row_size()));
      StepOutput r = backend.step_observation(session, std::move(o));
      actions.push_back(r.action);
      skills.push_back(r.skill);
    }
  } catch (...) {
    backend.close(session);
    throw;
  }
  backend.close(session);
  return {{"dataset", dataset.string()}, {"demo", demo}, {"task", name}, {"actions", actions}, {"skills", skills}};
}

std::vector<StepOutput> PolicyBackend::step(const std::vector<StepInput>& batch) {
  std::vector<StepOutput> out(batch.size());
  std::vector<int64_t> ids;
  std::vector<sim::Observation> decoded(batch.size());
  for (size_t i = 0; i < batch.size(); ++i) {
    ids.push_back(batch[i].session);
    if (!sessions_.count(batch[i].session))
      out[i].error = "no session " + std::to_string(batch[i].session);
    else
      out[i].error = decode(batch[i].obs, decoded[i]);
  }
  act(ids, decoded, out);
  return out;
}

StepOutput PolicyBackend::step_observation(int64_t session, sim::Observation obs) {
  std::vector<StepOutput> out(1);
  if (!sessions_.count(session)) throw Error("no session " + std::to_string(session));
  std::vector<sim::Observation> o{std::move(obs)};
  act({session}, o, out);
  return out.front();
}

void PolicyBackend::act(const std::vector<int64_t>& batch, std::vector<sim::Observation>& decoded,
                        std::vector<StepOutput>& out) {
  // The valid steps in slot order: the same batch as an in-process rollout of those envs.
  std::vector<std::pair<int, size_t>> order;  // slot, input
  for (size_t i = 0; i < batch.size(); ++i)
    if (out[i].error.empty()) order.emplace_back(sessions_.at(batch[i]).slot, i);
  if (order.empty()) return;
  std::sort(order.begin(), order.end());
  std::vector<int> slots;
  std::vector<sim::Observation> obs;
  std::vector<std::string> instructions;
  for (const auto& [slot, i] : order) {
    slots.push_back(slot);
    obs.push_back(std::move(decoded[i]));
    instructions.push_back(sessions_.at(batch[i]).task->language);
  }
  const std::vector<policy::Action> actions = policy_->act_some(slots, obs, instructions);
  const std::vector<int> skills = policy_->current_skills();
  for (size_t r = 0; r < order.size(); ++r) {
    const size_t i = order[r].second;
    Session& s = sessions_.at(batch[i]);
    out[i].action.assign(actions[r].begin(), actions[r].end());
    out[i].skill = skills[static_cast<size_t>(s.slot)];
    out[i].skill_changed = plan_.hierarchical && out[i].skill != s.skill;
    s.skill = out[i].skill;
  }
}

}  // namespace lotus::serve
