// The system file's reader (docs/systems.md). Every defect is a one-line InputError naming the
// field by its JSON path, found before anything flies; unknown keys are errors (a misspelt key
// must not silently fly a default).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "detail/json_fields.hpp"
#include "detail/json_values.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/sim/system.hpp"

namespace lbmpc {
namespace {

using json = nlohmann::json;
using namespace detail::json_fields;
using namespace detail::json_values;

void known_keys(const json& obj, const std::string& path, std::initializer_list<const char*> keys) {
  for (const auto& [key, value] : obj.items()) {
    if (std::find_if(keys.begin(), keys.end(), [&](const char* k) { return key == k; }) != keys.end()) continue;
    std::string list;
    for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
    fail(child(path, key.c_str()) + ": unknown key (known: " + list + ")");
  }
}

bool read_bool(const json& v, const std::string& path) {
  if (!v.is_boolean()) fail(path + ": expected true or false, got " + v.dump());
  return v.get<bool>();
}

double read_at_least(const json& v, const std::string& path, double lo, bool strict) {
  const double x = read_number(v, path);
  if (strict ? !(x > lo) : !(x >= lo)) fail(path + ": must be " + (strict ? "> " : ">= ") + json(lo).dump() + ", got " + v.dump());
  return x;
}

// A per-state vector, or one number for every state.
Eigen::VectorXd read_per_state(const json& v, const std::string& path, long n) {
  if (v.is_number()) return Eigen::VectorXd::Constant(n, read_number(v, path));
  return read_vector(v, path, n);
}

std::string resolve(const std::string& base_dir, const std::string& file) {
  const std::filesystem::path p(file);
  return p.is_absolute() ? file : (std::filesystem::path(base_dir) / p).string();
}

std::vector<std::string> read_names(const json& v, const std::string& path, long count) {
  require_array(v, path, "an array of names");
  if (v.size() != static_cast<std::size_t>(count))
    fail(path + ": expected " + std::to_string(count) + " names, got " + std::to_string(v.size()));
  std::vector<std::string> names;
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::string name = read_string(v[i], index_path(path, i));
    if (name.empty()) fail(index_path(path, i) + ": empty name");
    if (name.find_first_of(",\"\n\r") != std::string::npos)
      fail(index_path(path, i) + ": a name may not hold a comma, quote or line break (CSV header)");
    names.push_back(std::move(name));
  }
  return names;
}

NoiseSpec read_noise(const json& v, const std::string& path, long n, const SystemSpec& system, bool measurement) {
  require_object(v, path);
  NoiseSpec noise;
  const std::string kind = read_string(require(v, "kind", path), child(path, "kind"));
  if (kind == "none") {
    known_keys(v, path, {"kind"});
  } else if (kind == "gaussian") {
    known_keys(v, path, {"kind", "std"});
    noise.kind = NoiseKind::Gaussian;
    noise.std = read_per_state(require(v, "std", path), child(path, "std"), n);
    for (Eigen::Index i = 0; i < n; ++i)
      if (noise.std(i) < 0) fail(index_path(child(path, "std"), static_cast<std::size_t>(i)) + ": must be >= 0");
  } else if (kind == "uniform" && !measurement) {
    known_keys(v, path, {"kind", "lower", "upper", "box", "fraction"});
    noise.kind = NoiseKind::Uniform;
    if (const json* box = optional(v, "box")) {
      if (v.contains("lower") || v.contains("upper")) fail(path + ": give either \"box\" or \"lower\" and \"upper\"");
      if (read_string(*box, child(path, "box")) != "W") fail(child(path, "box") + ": expected \"W\", got " + box->dump());
      if (!system.design)
        fail(child(path, "box") + ": \"W\" is the design's disturbance box, and this system has no \"design\"");
      const double fraction = optional(v, "fraction") ? read_at_least(v["fraction"], child(path, "fraction"), 0, false) : 1.0;
      noise.lower = fraction * system.design->w_lower;
      noise.upper = fraction * system.design->w_upper;
    } else {
      if (v.contains("fraction")) fail(child(path, "fraction") + ": only with \"box\": \"W\"");
      noise.lower = read_per_state(require(v, "lower", path), child(path, "lower"), n);
      noise.upper = read_per_state(require(v, "upper", path), child(path, "upper"), n);
      for (Eigen::Index i = 0; i < n; ++i)
        if (noise.lower(i) > noise.upper(i))
          fail(index_path(child(path, "lower"), static_cast<std::size_t>(i)) + ": above upper");
    }
  } else {
    fail(child(path, "kind") + ": expected " + (measurement ? "none or gaussian" : "none, gaussian or uniform") +
         ", got " + v["kind"].dump());
  }
  return noise;
}

// plant.mismatch[i]: {"matrix": "A"|"B"|"s", "row", "col", "scale" | "offset"}: the true entry is
// the nominal one times scale, or plus offset.
void read_mismatch(const json& v, const std::string& path, const NominalModel& model, SystemSpec& system) {
  require_array(v, path, "an array of entries");
  const long n = static_cast<long>(model.A.rows()), m = static_cast<long>(model.B.cols());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = index_path(path, i);
    require_object(v[i], at);
    known_keys(v[i], at, {"matrix", "row", "col", "scale", "offset"});
    const std::string matrix = read_string(require(v[i], "matrix", at), child(at, "matrix"));
    if (matrix != "A" && matrix != "B" && matrix != "s") fail(child(at, "matrix") + ": expected A, B or s, got " + v[i]["matrix"].dump());
    const int row = read_int(require(v[i], "row", at), child(at, "row"), -1000000, 1000000);
    if (row < 0 || row >= n)
      fail(child(at, "row") + ": " + std::to_string(row) + " is outside the model's " + std::to_string(n) + " states");
    int col = 0;
    if (matrix != "s") {
      const long cols = matrix == "A" ? n : m;
      col = read_int(require(v[i], "col", at), child(at, "col"), -1000000, 1000000);
      if (col < 0 || col >= cols)
        fail(child(at, "col") + ": " + std::to_string(col) + " is outside the model's " + std::to_string(cols) +
             (matrix == "A" ? " states" : " inputs"));
    } else if (v[i].contains("col")) {
      fail(child(at, "col") + ": s has no columns");
    }
    const bool has_scale = v[i].contains("scale"), has_offset = v[i].contains("offset");
    if (has_scale == has_offset) fail(at + ": give either \"scale\" or \"offset\"");
    const double nominal = matrix == "A" ? model.A(row, col) : matrix == "B" ? model.B(row, col) : model.s(row);
    const double delta = has_scale ? (read_number(v[i]["scale"], child(at, "scale")) - 1.0) * nominal
                                   : read_number(v[i]["offset"], child(at, "offset"));
    double& target = matrix == "A" ? system.plant_dA(row, col) : matrix == "B" ? system.plant_dB(row, col) : system.plant_ds(row);
    target += delta;
  }
}

void read_plant(const json& v, const NominalModel& model, SystemSpec& system) {
  require_object(v, "plant");
  const long n = static_cast<long>(model.A.rows()), m = static_cast<long>(model.B.cols());
  std::string kind = "linear";
  if (const json* k = optional(v, "kind")) kind = read_string(*k, "plant.kind");
  if (kind == "quadrotor") {
    known_keys(v, "plant", {"kind", "mass", "thrust_efficiency", "ground_effect_radius", "drag", "disturbance",
                            "measurement_noise", "noise"});
    if (n != quadrotor::kStates || m != quadrotor::kInputs)
      fail("plant.kind: \"quadrotor\" is the simulated quadrotor of n = 10, m = 3; the model has n = " +
           std::to_string(n) + ", m = " + std::to_string(m));
    system.plant_kind = SystemPlantKind::Quadrotor;
    QuadrotorPlantSettings& q = system.quadrotor;
    if (const json* x = optional(v, "mass")) q.mass = read_at_least(*x, "plant.mass", 0, true);
    if (const json* x = optional(v, "thrust_efficiency")) q.thrust_efficiency = read_at_least(*x, "plant.thrust_efficiency", 0, true);
    if (const json* x = optional(v, "drag")) q.drag = read_at_least(*x, "plant.drag", 0, false);
    if (const json* x = optional(v, "ground_effect_radius")) {
      const double r = read_at_least(*x, "plant.ground_effect_radius", 0, false);
      q.ground_effect = r > 0;
      if (r > 0) q.rotor_radius = r;
    }
    if (const json* x = optional(v, "disturbance"))
      q.process_noise_std = read_at_least(*x, "plant.disturbance", 0, false) * QuadrotorPlantSettings::default_process_noise_std();
    if (const json* x = optional(v, "measurement_noise"))
      q.measurement_noise_std =
          read_at_least(*x, "plant.measurement_noise", 0, false) * QuadrotorPlantSettings::default_measurement_noise_std();
    if (const json* x = optional(v, "noise")) q.noise = read_bool(*x, "plant.noise");
    return;
  }
  if (kind != "linear") fail("plant.kind: expected linear or quadrotor, got " + v["kind"].dump());
  known_keys(v, "plant", {"kind", "A", "B", "s", "mismatch", "mismatch_scale", "process_noise", "noise_scale",
                          "measurement_noise", "measurement_noise_scale", "schedule", "schedule_scale"});
  // A plant of another size is a wrong shape of plant.A/B/s: the reader names the entry.
  if (const json* x = optional(v, "A")) system.plant_dA = read_matrix(*x, "plant.A", n, n) - model.A;
  if (const json* x = optional(v, "B")) system.plant_dB = read_matrix(*x, "plant.B", n, m) - model.B;
  if (const json* x = optional(v, "s")) system.plant_ds = read_vector(*x, "plant.s", n) - model.s;
  if (const json* x = optional(v, "mismatch")) read_mismatch(*x, "plant.mismatch", model, system);
  if (const json* x = optional(v, "mismatch_scale")) system.mismatch_scale = read_at_least(*x, "plant.mismatch_scale", 0, false);
  if (const json* x = optional(v, "process_noise")) system.process_noise = read_noise(*x, "plant.process_noise", n, system, false);
  if (const json* x = optional(v, "noise_scale")) system.noise_scale = read_at_least(*x, "plant.noise_scale", 0, false);
  if (const json* x = optional(v, "measurement_noise"))
    system.measurement_noise = read_noise(*x, "plant.measurement_noise", n, system, true);
  if (const json* x = optional(v, "measurement_noise_scale"))
    system.measurement_noise_scale = read_at_least(*x, "plant.measurement_noise_scale", 0, false);
  if (const json* x = optional(v, "schedule_scale")) system.schedule_scale = read_at_least(*x, "plant.schedule_scale", 0, false);
  if (const json* x = optional(v, "schedule")) {
    require_array(*x, "plant.schedule", "an array of disturbances");
    for (std::size_t i = 0; i < x->size(); ++i) {
      const std::string at = index_path("plant.schedule", i);
      const json& e = (*x)[i];
      require_object(e, at);
      known_keys(e, at, {"name", "start", "end", "every", "offset"});
      DisturbanceEvent event;
      if (const json* s = optional(e, "name")) event.name = read_string(*s, child(at, "name"));
      event.start = read_int(require(e, "start", at), child(at, "start"), 0, 100000000);
      if (const json* s = optional(e, "end")) event.end = read_int(*s, child(at, "end"), event.start + 1, 100000000);
      if (const json* s = optional(e, "every")) event.every = read_int(*s, child(at, "every"), 1, 100000000);
      if (event.every > 0 && (event.end < 0 || event.end - event.start > event.every))
        fail(child(at, "end") + ": a repeating disturbance needs an end with end - start <= every");
      event.offset = read_per_state(require(e, "offset", at), child(at, "offset"), n);
      system.disturbances.push_back(std::move(event));
    }
  }
}

LearnedParameter read_parameter(const json& v, const std::string& at, long n, long m) {
  require_object(v, at);
  known_keys(v, at, {"matrix", "row", "col", "lower", "upper", "prior", "name"});
  LearnedParameter p;
  const std::string matrix = read_string(require(v, "matrix", at), child(at, "matrix"));
  if (matrix == "L") p.kind = ParameterKind::A;
  else if (matrix == "M") p.kind = ParameterKind::B;
  else if (matrix == "t") p.kind = ParameterKind::Offset;
  else fail(child(at, "matrix") + ": expected L, M or t (the corrections of A, B, s), got " + v["matrix"].dump());
  p.row = read_int(require(v, "row", at), child(at, "row"), -1000000, 1000000);
  if (p.row < 0 || p.row >= n)
    fail(child(at, "row") + ": " + std::to_string(p.row) + " is outside the model's " + std::to_string(n) + " states");
  if (p.kind != ParameterKind::Offset) {
    const long cols = p.kind == ParameterKind::A ? n : m;
    p.col = read_int(require(v, "col", at), child(at, "col"), -1000000, 1000000);
    if (p.col < 0 || p.col >= cols)
      fail(child(at, "col") + ": " + std::to_string(p.col) + " is outside the model's " + std::to_string(cols) +
           (p.kind == ParameterKind::A ? " states" : " inputs"));
  } else if (v.contains("col")) {
    fail(child(at, "col") + ": t has no columns");
  }
  p.lower = read_number(require(v, "lower", at), child(at, "lower"));
  p.upper = read_number(require(v, "upper", at), child(at, "upper"));
  if (p.lower > p.upper) fail(child(at, "lower") + ": " + json(p.lower).dump() + " is above upper " + json(p.upper).dump());
  p.prior = optional(v, "prior") != nullptr ? read_number(v["prior"], child(at, "prior")) : std::clamp(0.0, p.lower, p.upper);
  if (p.prior < p.lower || p.prior > p.upper)
    fail(child(at, "prior") + ": " + json(p.prior).dump() + " is outside the bounds [" + json(p.lower).dump() + ", " +
         json(p.upper).dump() + "]");
  if (const json* s = optional(v, "name")) {
    p.name = read_string(*s, child(at, "name"));
  } else {
    p.name = matrix + "_" + std::to_string(p.row) + (p.kind == ParameterKind::Offset ? "" : "_" + std::to_string(p.col));
  }
  return p;
}

void read_learning(const json& v, SystemSpec& system) {
  require_object(v, "learning");
  known_keys(v, "learning", {"oracle", "enabled", "parameters", "rls", "ekf"});
  const long n = system.num_states(), m = system.num_inputs();
  if (const json* x = optional(v, "oracle")) {
    const std::string name = read_string(*x, "learning.oracle");
    const auto kind = oracle_kind_from_string(name);
    if (!kind) fail("learning.oracle: expected none, constant, rls or ekf, got " + x->dump());
    system.oracle = *kind;
  }
  if (const json* x = optional(v, "enabled")) system.learning = read_bool(*x, "learning.enabled");
  if (const json* x = optional(v, "parameters")) {
    require_array(*x, "learning.parameters", "an array of learned entries");
    for (std::size_t i = 0; i < x->size(); ++i)
      system.structure.parameters.push_back(read_parameter((*x)[i], index_path("learning.parameters", i), n, m));
  }
  if (const json* r = optional(v, "rls")) {
    require_object(*r, "learning.rls");
    known_keys(*r, "learning.rls", {"forgetting_factor", "prior_weight", "bound_covariance"});
    if (const json* x = optional(*r, "forgetting_factor")) system.rls.forgetting_factor = read_number(*x, "learning.rls.forgetting_factor");
    if (const json* x = optional(*r, "prior_weight")) system.rls.prior_weight = read_number(*x, "learning.rls.prior_weight");
    if (const json* x = optional(*r, "bound_covariance")) system.rls.bound_covariance = read_bool(*x, "learning.rls.bound_covariance");
  }
  if (const json* e = optional(v, "ekf")) {
    require_object(*e, "learning.ekf");
    known_keys(*e, "learning.ekf", {"initial_std_fraction", "random_walk_fraction", "measurement_std"});
    if (const json* x = optional(*e, "initial_std_fraction"))
      system.ekf.initial_std_fraction = read_number(*x, "learning.ekf.initial_std_fraction");
    if (const json* x = optional(*e, "random_walk_fraction"))
      system.ekf.random_walk_fraction = read_number(*x, "learning.ekf.random_walk_fraction");
    if (const json* x = optional(*e, "measurement_std"))
      system.ekf.measurement_std = read_per_state(*x, "learning.ekf.measurement_std", n);
  }
}

// estimator: {"kind": "none"} or {"kind": "kalman", "measured": [indices], "process_std",
// "measurement_std" (per state; default the plant's Gaussian measurement noise, at least 1e-6),
// "initial_std", "initial_estimate"}.
void read_estimator(const json& v, SystemSpec& system) {
  require_object(v, "estimator");
  const long n = system.num_states();
  const std::string kind = read_string(require(v, "kind", "estimator"), "estimator.kind");
  if (kind == "none") {
    known_keys(v, "estimator", {"kind"});
    system.estimator = EstimatorKind::None;
    return;
  }
  if (kind != "kalman") fail("estimator.kind: expected none or kalman, got " + v["kind"].dump());
  known_keys(v, "estimator", {"kind", "measured", "process_std", "measurement_std", "initial_std", "initial_estimate"});
  system.estimator = EstimatorKind::Kalman;
  KalmanSettings& k = system.kalman;
  if (const json* x = optional(v, "measured")) {
    require_array(*x, "estimator.measured", "an array of state indices");
    for (std::size_t i = 0; i < x->size(); ++i) {
      const int index = read_int((*x)[i], index_path("estimator.measured", i), -1000000, 1000000);
      if (index < 0 || index >= n)
        fail(index_path("estimator.measured", i) + ": " + std::to_string(index) + " is outside the model's " +
             std::to_string(n) + " states");
      if (std::find(k.measured.begin(), k.measured.end(), index) != k.measured.end())
        fail(index_path("estimator.measured", i) + ": state " + std::to_string(index) + " is listed twice");
      k.measured.push_back(index);
    }
  }
  k.process_std = read_per_state(require(v, "process_std", "estimator"), "estimator.process_std", n);
  if (const json* x = optional(v, "measurement_std")) {
    k.measurement_std = read_per_state(*x, "estimator.measurement_std", n);
  } else {
    // what the plant's measurement noise is, as the built-in quadrotor flights' filter takes it
    const NoiseSpec& noise = system.measurement_noise;
    const QuadrotorPlantSettings& q = system.quadrotor;
    const Eigen::VectorXd plant_std =
        system.plant_kind == SystemPlantKind::Quadrotor
            ? (q.measurement_noise_std.size() ? q.measurement_noise_std : QuadrotorPlantSettings::default_measurement_noise_std())
            : noise.kind == NoiseKind::Gaussian ? noise.std : Eigen::VectorXd::Zero(n);
    k.measurement_std = plant_std.cwiseMax(1e-6);
  }
  if (const json* x = optional(v, "initial_std")) k.initial_std = read_at_least(*x, "estimator.initial_std", 0, true);
  if (const json* x = optional(v, "initial_estimate")) system.initial_estimate = read_vector(*x, "estimator.initial_estimate", n);
}

void read_references(const json& v, SystemSpec& system) {
  require_object(v, "references");
  const long n = system.num_states();
  ReferenceSpec& r = system.references;
  const std::string kind = read_string(require(v, "kind", "references"), "references.kind");
  if (kind == "constant") {
    known_keys(v, "references", {"kind", "target"});
    r.kind = ReferenceKind::Constant;
    r.target = read_vector(require(v, "target", "references"), "references.target", n);
  } else if (kind == "schedule") {
    known_keys(v, "references", {"kind", "targets"});
    r.kind = ReferenceKind::Schedule;
    const json& list = require(v, "targets", "references");
    require_array(list, "references.targets", "an array of {\"start\", \"target\"}");
    if (list.empty()) fail("references.targets: at least one target");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string at = index_path("references.targets", i);
      require_object(list[i], at);
      known_keys(list[i], at, {"start", "target"});
      const int start = read_int(require(list[i], "start", at), child(at, "start"), 0, 100000000);
      if (i == 0 && start != 0) fail(child(at, "start") + ": the first target starts at step 0");
      if (i > 0 && start <= r.starts.back()) fail(child(at, "start") + ": must be after the previous target's start");
      r.starts.push_back(start);
      r.targets.push_back(read_vector(require(list[i], "target", at), child(at, "target"), n));
    }
  } else if (kind == "random") {
    known_keys(v, "references", {"kind", "lower", "upper", "every", "seed"});
    r.kind = ReferenceKind::Random;
    r.lower = read_vector(require(v, "lower", "references"), "references.lower", n);
    r.upper = read_vector(require(v, "upper", "references"), "references.upper", n);
    for (Eigen::Index i = 0; i < n; ++i)
      if (r.lower(i) > r.upper(i)) fail(index_path("references.lower", static_cast<std::size_t>(i)) + ": above upper");
    if (const json* x = optional(v, "every")) r.every = read_int(*x, "references.every", 1, 100000000);
    if (const json* x = optional(v, "seed")) r.seed = static_cast<unsigned>(read_int(*x, "references.seed", 0, 2147483647));
  } else {
    fail("references.kind: expected constant, schedule or random, got " + v["kind"].dump());
  }
}

}  // namespace

SystemSpec system_from_json(const std::string& text, const std::string& base_dir) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    fail(std::string("system: invalid JSON: ") + e.what());
  }
  require_object(root, "system");
  known_keys(root, "", {"format", "version", "name", "note", "names", "design", "problem", "N", "soft", "period",
                        "plant", "learning", "estimator", "references", "initial_state", "steps", "seed"});
  if (const json* f = optional(root, "format"); f == nullptr || !f->is_string() || *f != "lbmpc-system")
    fail("format: expected \"lbmpc-system\"");
  if (const json* v = optional(root, "version"); v != nullptr && read_int(*v, "version", 0, 1000000) != 1)
    fail("version: only version 1 is known");
  SystemSpec system;
  if (const json* v = optional(root, "name")) system.name = read_string(*v, "name");

  // The nominal model: a design (inline or by path), a problem file, or the built-in quadrotor.
  const json* design = optional(root, "design");
  const json* problem = optional(root, "problem");
  if ((design == nullptr) == (problem == nullptr)) fail("design: give either \"design\" (a design spec) or \"problem\"");
  if (design != nullptr) {
    if (design->is_string()) {
      const std::string path = resolve(base_dir, design->get<std::string>());
      try {
        system.design = design::read_design_spec_file(path);
      } catch (const InputError& e) {
        fail(std::string("design: ") + e.what());
      }
    } else {
      require_object(*design, "design");
      try {
        system.design = design::design_spec_from_json(design->dump());
      } catch (const InputError& e) {
        fail(std::string("design.") + e.what());
      }
    }
  } else {
    const std::string name = read_string(*problem, "problem");
    if (name == "quadrotor") {
      system.builtin_quadrotor = true;
    } else {
      const std::string path = resolve(base_dir, name);
      try {
        system.problem = read_problem_file(path);
      } catch (const InputError& e) {
        fail(std::string("problem: ") + e.what());
      }
    }
  }
  const NominalModel model = system_model(system);
  const long n = static_cast<long>(model.A.rows()), m = static_cast<long>(model.B.cols());
  system.plant_dA = Eigen::MatrixXd::Zero(n, n);
  system.plant_dB = Eigen::MatrixXd::Zero(n, m);
  system.plant_ds = Eigen::VectorXd::Zero(n);
  system.structure.n = static_cast<int>(n);
  system.structure.m = static_cast<int>(m);
  system.learning = true;
  system.oracle = OracleKind::None;

  if (const json* v = optional(root, "names")) {
    require_object(*v, "names");
    known_keys(*v, "names", {"states", "inputs"});
    if (const json* s = optional(*v, "states")) system.state_names = read_names(*s, "names.states", n);
    if (const json* s = optional(*v, "inputs")) system.input_names = read_names(*s, "names.inputs", m);
  }
  if (const json* v = optional(root, "N")) system.N = read_int(*v, "N", 1, 100000);
  if (const json* v = optional(root, "soft")) system.soft = read_bool(*v, "soft");
  system.period = read_at_least(require(root, "period", "system"), "period", 0, true);
  if (const json* v = optional(root, "plant")) read_plant(*v, model, system);
  if (const json* v = optional(root, "learning")) {
    system.oracle = OracleKind::Rls;
    read_learning(*v, system);
  }
  if (const json* v = optional(root, "estimator")) read_estimator(*v, system);
  read_references(require(root, "references", "system"), system);
  system.x0 = read_vector(require(root, "initial_state", "system"), "initial_state", n);
  if (const json* v = optional(root, "steps")) system.steps = read_int(*v, "steps", 1, 100000000);
  if (const json* v = optional(root, "seed")) system.seed = static_cast<unsigned>(read_int(*v, "seed", 0, 2147483647));
  throw_if_error(system.validate());
  return system;
}

SystemSpec read_system_file(const std::string& path) {
  const std::string text = read_text_file(path);
  try {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    SystemSpec system = system_from_json(text, dir.empty() ? "." : dir);
    system.source = path;
    return system;
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace lbmpc
