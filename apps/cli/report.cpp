#include "report.hpp"

#include <sys/utsname.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>
#include <thread>

#include "lbmpc/build_info.hpp"
#include "lbmpc/error.hpp"

namespace lbmpc::cli {

nlohmann::ordered_json build_json() {
  const BuildInfo b = build_info();
  nlohmann::ordered_json j;
  j["compiler"] = std::string(b.compiler);
  j["flags"] = std::string(b.flags);
  j["build_type"] = std::string(b.build_type);
  j["version"] = std::string(b.version);
  return j;
}

nlohmann::ordered_json machine_json() {
  std::string cpu = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0 || line.rfind("Model", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) cpu = line.substr(colon + 2);
      break;
    }
  }
  utsname u{};
  std::string os = "unknown";
  if (uname(&u) == 0) os = std::string(u.sysname) + " " + u.release + " " + u.machine;
  nlohmann::ordered_json j;
  j["cpu"] = cpu;
  j["logical_cores"] = std::thread::hardware_concurrency();
  j["os"] = os;
  return j;
}

nlohmann::ordered_json result_json(const ScenarioResult& r) {
  nlohmann::ordered_json j;
  j["solver"] = std::string(to_string(r.solver));
  j["N"] = r.N;
  j["steps"] = r.steps;
  j["median_us"] = r.median_us;
  j["mean_us"] = r.mean_us;
  j["p99_us"] = r.p99_us;
  j["max_us"] = r.max_us;
  j["mean_iterations"] = r.mean_iterations;
  j["mean_polish_attempts"] = r.mean_polish_attempts;
  j["max_iterations"] = r.max_iterations;
  j["failures"] = r.failures;
  j["fallbacks"] = r.fallbacks;
  j["softened_steps"] = r.softened_steps;
  j["max_slack"] = r.max_slack;
  j["state_violations"] = r.state_violations;
  j["max_state_violation"] = r.max_state_violation;
  j["tracking_cost"] = r.tracking_cost;
  j["input_violations"] = r.input_violations;
  j["max_u0_difference"] = r.max_u0_difference;
  if (r.solver == SolverKind::Auto)
    j["auto_paths"] = {{"unconstrained", r.unconstrained_steps},
                       {"riccati_active_set", r.riccati_active_set_steps},
                       {"handed_over", r.handed_over_steps}};
  return j;
}

std::string auto_paths_text(int unconstrained, int riccati_active_set, int handed_over, int steps) {
  return "auto paths: unconstrained " + std::to_string(unconstrained) + ", Riccati active set " +
         std::to_string(riccati_active_set) + ", handed over " + std::to_string(handed_over) + " (of " +
         std::to_string(steps) + " steps)\n";
}

std::string soft_text(const ScenarioResult& r) {
  std::ostringstream out;
  out << "fallbacks " << r.fallbacks << ", softened " << r.softened_steps << " (largest slack " << std::setprecision(3)
      << r.max_slack << "), state violations " << r.state_violations << " (worst " << r.max_state_violation
      << "), tracking cost " << std::setprecision(4) << r.tracking_cost << "\n";
  return out.str();
}

namespace {
std::ofstream open_for_writing(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out << std::setprecision(10);
  return out;
}
}  // namespace

void write_results_json(const std::string& path, const BenchMeta& meta, const std::vector<ScenarioResult>& results,
                        const std::vector<Skipped>& skipped) {
  nlohmann::ordered_json j;
  j["scenario"] = meta.scenario;
  j["oracle"] = meta.oracle;
  if (!meta.replay.empty()) j["replay"] = meta.replay;
  j["steps"] = meta.steps;
  j["deadline_us"] = meta.deadline_us;
  j["build"] = build_json();
  j["machine"] = machine_json();
  double largest = 0;
  for (const auto& r : results) largest = std::max(largest, r.max_u0_difference);
  j["max_u0_difference"] = largest;
  j["results"] = nlohmann::ordered_json::array();
  for (const auto& r : results) j["results"].push_back(result_json(r));
  j["skipped"] = nlohmann::ordered_json::array();
  for (const auto& s : skipped)
    j["skipped"].push_back({{"solver", std::string(to_string(s.solver))}, {"N", s.N}, {"reason", s.reason}});
  open_for_writing(path) << j.dump(2) << "\n";
}

void write_solves_csv(const std::string& path, const std::vector<ScenarioResult>& results,
                      const std::vector<int>& step_numbers) {
  std::ofstream out = open_for_writing(path);
  const Eigen::Index m = results.empty() || results[0].u0.empty() ? 0 : results[0].u0[0].size();
  out << "solver,N,step,iterations,solve_us,status";
  for (Eigen::Index i = 0; i < m; ++i) out << ",u0_" << i;
  out << ",path\n";  // auto's path of the step (empty for the other solvers)
  for (const auto& r : results) {
    for (int k = 0; k < r.steps; ++k) {
      const int step = k < static_cast<int>(step_numbers.size()) ? step_numbers[k] : k;
      out << to_string(r.solver) << "," << r.N << "," << step << "," << r.iterations[k] << "," << r.solve_us[k] << ","
          << to_string(r.status[k]);
      for (Eigen::Index i = 0; i < m; ++i) out << "," << r.u0[k](i);
      out << "," << (k < static_cast<int>(r.paths.size()) ? to_string(r.paths[k]) : std::string_view{}) << "\n";
    }
  }
}

std::string markdown_tables(const BenchMeta& meta, const std::vector<ScenarioResult>& results,
                            const std::vector<Skipped>& skipped) {
  std::vector<SolverKind> solvers;
  std::vector<int> horizons;
  std::map<std::pair<int, int>, const ScenarioResult*> cell;
  for (const auto& r : results) {
    if (std::find(solvers.begin(), solvers.end(), r.solver) == solvers.end()) solvers.push_back(r.solver);
    if (std::find(horizons.begin(), horizons.end(), r.N) == horizons.end()) horizons.push_back(r.N);
    cell[{r.N, static_cast<int>(r.solver)}] = &r;
  }
  std::sort(horizons.begin(), horizons.end());
  std::ostringstream md;
  md << std::fixed;
  if (meta.replay.empty())
    md << "Scenario `" << meta.scenario << "`, oracle `" << meta.oracle << "`, " << meta.steps
       << " closed-loop steps per horizon; every solver solves every step's QP.\n\n";
  else
    md << "Replay of `" << meta.replay << "`: " << meta.steps
       << " recorded steps; every solver solves every recorded step's QP, in order.\n\n";
  md << "Median solve time per step in microseconds, p99 in brackets (the paper's Tables I and II give the mean in ms).\n\n";
  md << "| N |";
  for (SolverKind s : solvers) md << " " << to_string(s) << " |";
  md << "\n|---:|";
  for (std::size_t i = 0; i < solvers.size(); ++i) md << "---:|";
  md << "\n";
  for (int N : horizons) {
    md << "| " << N << " |";
    for (SolverKind s : solvers) {
      const auto it = cell.find({N, static_cast<int>(s)});
      if (it == cell.end()) {
        md << " - |";
      } else {
        md << std::setprecision(1) << " " << it->second->median_us << " (" << it->second->p99_us << ") |";
      }
    }
    md << "\n";
  }
  md << "\n| solver | N | median us | mean us | p99 us | max us | mean it. | max it. | failures | max abs(u0 - u0 of "
     << to_string(solvers.empty() ? SolverKind::SparseIpm : solvers.front()) << ") |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (SolverKind s : solvers) {
    for (int N : horizons) {
      const auto it = cell.find({N, static_cast<int>(s)});
      if (it == cell.end()) continue;
      const ScenarioResult& r = *it->second;
      md << "| " << to_string(s) << " | " << N << " | " << std::setprecision(1) << r.median_us << " | " << r.mean_us
         << " | " << r.p99_us << " | " << r.max_us << " | " << std::setprecision(2) << r.mean_iterations << " | "
         << r.max_iterations << " | " << r.failures << " | " << std::scientific << std::setprecision(1)
         << r.max_u0_difference << std::fixed << " |\n";
    }
  }
  for (const auto& s : skipped) md << "\n" << to_string(s.solver) << " not run at N = " << s.N << ": " << s.reason << ".";
  if (!skipped.empty()) md << "\n";
  const nlohmann::ordered_json b = build_json(), m = machine_json();
  md << "\nBuilt with " << b["compiler"].get<std::string>() << ", flags `" << b["flags"].get<std::string>()
     << "`; run on " << m["cpu"].get<std::string>() << " (" << m["logical_cores"].get<unsigned>()
     << " logical cores), " << m["os"].get<std::string>() << ".\n";
  return md.str();
}

int run_script(const std::string& name, const char* env_override, const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::vector<std::string> candidates;
  if (const char* env = std::getenv(env_override)) candidates.emplace_back(env);
  // Installed beside this executable (any prefix), then the configured prefix, then the source tree.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / ".." / "share" / "lbmpc" / name).string());
  candidates.push_back(std::string(LBMPC_SCRIPT_DIR_INSTALLED) + "/" + name);
  candidates.push_back(std::string(LBMPC_SCRIPT_DIR_SOURCE) + "/" + name);
  std::string script;
  for (const auto& c : candidates)
    if (fs::exists(c)) {
      script = c;
      break;
    }
  if (script.empty()) return -1;
  // Debian's interpreter has python3-matplotlib; a pyenv python3 first on PATH may not.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::ostringstream cmd;
  cmd << python << " " << quote(script);
  for (const std::string& arg : args) cmd << " " << quote(arg);
  const int rc = std::system(cmd.str().c_str());
  return rc == 0 ? 0 : (rc < 0 ? -1 : 1);
}

int run_plot_script(const std::string& dir, double deadline_us) {
  std::ostringstream deadline;
  deadline << deadline_us;
  return run_script("plot_bench.py", "LBMPC_PLOT_SCRIPT", {dir, "--deadline-us", deadline.str()});
}

}  // namespace lbmpc::cli
