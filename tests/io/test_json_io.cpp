// JSON problem/step/solution I/O: exact round trips, the two stage and reference forms, and one
// InputError per kind of malformed input whose message names the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>

#include "lbmpc/io.hpp"
#include "support/input_error.hpp"

namespace lbmpc {
namespace {

using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.array() == b.array()).all();
}

// Values chosen to break a writer that does not print shortest round-trip doubles.
Problem small_problem(int N) {
  const int n = 2, m = 1;
  Problem p;
  p.dims = Dimensions::uniform(n, m, N, 4, 2, 2, N);
  p.A.resize(n, n);
  p.A << 1.0, 0.1, 1.0 / 3.0, 1.0 - 1e-16;
  p.B.resize(n, m);
  p.B << 5e-324, 0.1 + 0.2;
  p.s.resize(n);
  p.s << -0.0, 123456789.123456789;
  p.K.resize(m, n);
  p.K << -1.7976931348623157e308, 2.2250738585072014e-308;
  p.Qt = Eigen::MatrixXd::Identity(n, n);
  p.Qtf = 2.0 * Eigen::MatrixXd::Identity(n, n);
  p.Qtf(0, 1) = p.Qtf(1, 0) = 0.3;
  p.R = Eigen::MatrixXd::Constant(m, m, 0.7);
  p.stages.resize(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) {
    auto& st = p.stages[static_cast<std::size_t>(i)];
    st.Fx.resize(4, n);
    st.Fx << 1, 0, 0, 1, -1, 0, 0, -1;
    st.fx = Eigen::VectorXd::Constant(4, 1.5 + i);
    st.Fu.resize(2, m);
    st.Fu << 1, -1;
    st.fu = Eigen::VectorXd::Constant(2, 0.25 / (i + 1));
  }
  p.terminal.F_xTheta = Eigen::MatrixXd::Identity(2, n);
  p.terminal.F_theta.resize(2, m);
  p.terminal.F_theta << 1, -1;
  p.terminal.f_xTheta = Eigen::VectorXd::Constant(2, 3.0);
  return p;
}

void expect_same_problem(const Problem& a, const Problem& b) {
  EXPECT_EQ(a.dims.n, b.dims.n);
  EXPECT_EQ(a.dims.m, b.dims.m);
  EXPECT_EQ(a.dims.N, b.dims.N);
  EXPECT_EQ(a.dims.lx, b.dims.lx);
  EXPECT_EQ(a.dims.lu, b.dims.lu);
  EXPECT_EQ(a.dims.lt, b.dims.lt);
  EXPECT_EQ(a.dims.j, b.dims.j);
  EXPECT_TRUE(same(a.A, b.A));
  EXPECT_TRUE(same(a.B, b.B));
  EXPECT_TRUE(same(a.s, b.s));
  EXPECT_TRUE(same(a.K, b.K));
  EXPECT_TRUE(same(a.Qt, b.Qt));
  EXPECT_TRUE(same(a.Qtf, b.Qtf));
  EXPECT_TRUE(same(a.R, b.R));
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    SCOPED_TRACE("stage " + std::to_string(i));
    EXPECT_TRUE(same(a.stages[i].Fx, b.stages[i].Fx));
    EXPECT_TRUE(same(a.stages[i].fx, b.stages[i].fx));
    EXPECT_TRUE(same(a.stages[i].Fu, b.stages[i].Fu));
    EXPECT_TRUE(same(a.stages[i].fu, b.stages[i].fu));
  }
  EXPECT_TRUE(same(a.terminal.F_xTheta, b.terminal.F_xTheta));
  EXPECT_TRUE(same(a.terminal.F_theta, b.terminal.F_theta));
  EXPECT_TRUE(same(a.terminal.f_xTheta, b.terminal.f_xTheta));
}

json base_doc(int N = 3) { return json::parse(problem_to_json(small_problem(N))); }

using test::error_of;

std::string problem_error(const std::string& text) {
  const std::string msg = error_of([&] { (void)problem_from_json(text); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  return msg;
}
std::string problem_error(const json& doc) { return problem_error(doc.dump()); }

struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& contents) {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() / ("lbmpc_test_json_" + std::to_string(rd()) + ".json");
    std::ofstream(path, std::ios::binary) << contents;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

TEST(JsonProblem, RoundTripIsExact) {
  const Problem p = small_problem(3);
  const std::string text = problem_to_json(p);
  const Problem q = problem_from_json(text);
  expect_same_problem(p, q);
  EXPECT_TRUE(std::signbit(q.s[0])) << "-0.0 lost its sign";
  EXPECT_EQ(problem_to_json(q), text);
}

TEST(JsonProblem, WritesDocumentedKeys) {
  const json doc = base_doc(3);
  EXPECT_EQ(doc.at("format"), "lbmpc-problem");
  EXPECT_EQ(doc.at("version"), 1);
  EXPECT_EQ(doc.at("N"), 3);
  EXPECT_EQ(doc.at("stages").size(), 3u);
  EXPECT_EQ(doc.at("A").size(), 2u);            // rows
  EXPECT_EQ(doc.at("B").at(1).size(), 1u);      // row-major: a row of B has m entries
  EXPECT_EQ(doc.at("K").size(), 1u);            // K is m x n
  EXPECT_EQ(doc.at("K").at(0).size(), 2u);
  EXPECT_EQ(doc.at("terminal").at("j"), 3);
  EXPECT_DOUBLE_EQ(doc.at("A").at(0).at(1).get<double>(), 0.1);  // row 0, column 1
}

TEST(JsonProblem, SingleStageExpandsToN) {
  json doc = base_doc(4);
  doc["stages"] = json::array({doc["stages"][2]});
  const Problem p = problem_from_json(doc.dump());
  ASSERT_EQ(p.stages.size(), 4u);
  EXPECT_EQ(p.dims.lx, std::vector<int>(4, 4));
  EXPECT_EQ(p.dims.lu, std::vector<int>(4, 2));
  const Problem ref = small_problem(4);
  for (const auto& st : p.stages) {
    EXPECT_TRUE(same(st.Fx, ref.stages[2].Fx));
    EXPECT_TRUE(same(st.fx, ref.stages[2].fx));
    EXPECT_TRUE(same(st.fu, ref.stages[2].fu));
  }
}

TEST(JsonProblem, PerStageRowCountsIncludingEmptyStage) {
  json doc = base_doc(3);
  doc["stages"][1]["Fx"] = json::array();
  doc["stages"][1]["fx"] = json::array();
  doc["stages"][1]["Fu"] = json::array();
  doc["stages"][1]["fu"] = json::array();
  doc["stages"][2]["Fx"] = {{1.0, 2.0}};
  doc["stages"][2]["fx"] = {7.0};
  const Problem p = problem_from_json(doc.dump());
  EXPECT_EQ(p.dims.lx, (std::vector<int>{4, 0, 1}));
  EXPECT_EQ(p.dims.lu, (std::vector<int>{2, 0, 2}));
  EXPECT_EQ(p.stages[1].Fx.rows(), 0);
  EXPECT_EQ(p.stages[1].Fx.cols(), 2);
  EXPECT_EQ(p.stages[1].Fu.cols(), 1);
  EXPECT_EQ(p.stages[2].Fx(0, 1), 2.0);
  // And back: the empty stage is written as empty lists and read again.
  const Problem q = problem_from_json(problem_to_json(p));
  expect_same_problem(p, q);
}

TEST(JsonProblem, IgnoresUnknownKeys) {
  json doc = base_doc(2);
  doc["comment"] = "made by hand";
  doc["terminal"]["future_field"] = {1, 2, 3};
  EXPECT_NO_THROW((void)problem_from_json(doc.dump()));
}

TEST(JsonProblemErrors, MissingKey) {
  json doc = base_doc();
  doc.erase("Qtf");
  EXPECT_THAT(problem_error(doc), HasSubstr("problem: missing key \"Qtf\""));
  doc = base_doc();
  doc["stages"][1].erase("fu");
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages[1]: missing key \"fu\""));
  doc = base_doc();
  doc["terminal"].erase("j");
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.terminal: missing key \"j\""));
}

TEST(JsonProblemErrors, WrongShapes) {
  json doc = base_doc();
  doc["stages"][1]["Fx"][2] = {1.0};
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages[1].Fx: row 2 has 1 entries, expected 2"));
  doc = base_doc();
  doc["A"].erase(1);
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.A: expected 2 rows, got 1"));
  doc = base_doc();
  doc["stages"][0]["fx"].erase(0);
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages[0].fx: expected 4 entries, got 3"));
  doc = base_doc();
  doc["s"].push_back(1.0);
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.s: expected 2 entries, got 3"));
  doc = base_doc();
  doc["terminal"]["F_theta"].erase(0);
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.terminal.F_theta: expected 2 rows, got 1"));
  doc = base_doc();
  doc["R"] = 5;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.R: expected an array of rows, got number"));
  doc = base_doc();
  doc["Qt"][0] = 1.0;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.Qt[0]: expected a row"));
}

TEST(JsonProblemErrors, OverflowingNumberIsNotFinite) {
  json doc = base_doc();
  doc["A"][1][0] = 123.0;
  std::string text = doc.dump();
  const auto at = text.find("123.0");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 5, "-1e400");
  EXPECT_THAT(problem_error(text), HasSubstr("problem.A[1][0]: not a finite number"));

  doc = base_doc();
  doc["stages"][2]["Fu"][1][0] = 456.0;
  text = doc.dump();
  text.replace(text.find("456.0"), 5, "1e400");
  EXPECT_THAT(problem_error(text), HasSubstr("problem.stages[2].Fu[1][0]: not a finite number"));
}

TEST(JsonProblemErrors, WrongTypes) {
  json doc = base_doc();
  doc["A"][0][1] = "0.1";
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.A[0][1]: expected a number, got string"));
  doc = base_doc();
  doc["terminal"]["f_xTheta"][1] = nullptr;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.terminal.f_xTheta[1]: expected a number, got null"));
  doc = base_doc();
  doc["n"] = "2";
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.n: expected an integer, got string"));
  doc = base_doc();
  doc["stages"][0] = json::array();
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages[0]: expected an object"));
  EXPECT_THAT(problem_error(std::string("[1, 2]")), HasSubstr("problem: expected a JSON object, got array"));
}

TEST(JsonProblemErrors, FormatAndVersion) {
  json doc = base_doc();
  doc["format"] = "lbmpc-step";
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.format: expected \"lbmpc-problem\""));
  doc = base_doc();
  doc.erase("format");
  EXPECT_THAT(problem_error(doc), HasSubstr("problem: missing key \"format\""));
  doc = base_doc();
  doc["version"] = 2;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.version: unsupported version 2"));
}

TEST(JsonProblemErrors, InvalidAndTruncatedJson) {
  const std::string good = base_doc().dump();
  std::string bad = good;
  bad.insert(bad.find("\"A\""), "tru");
  EXPECT_THAT(problem_error(bad), HasSubstr("problem: invalid JSON at byte"));
  EXPECT_THAT(problem_error(good.substr(0, good.size() / 2)), HasSubstr("problem: invalid JSON at byte"));
  EXPECT_THAT(problem_error(std::string()), HasSubstr("problem: invalid JSON"));
  EXPECT_THAT(problem_error(good + " {}"), HasSubstr("problem: invalid JSON"));
}

TEST(JsonProblemErrors, BadDimensions) {
  json doc = base_doc();
  doc["N"] = -1;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.N: must be >= 1"));
  doc["N"] = 0;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.N: must be >= 1"));
  doc["N"] = 2.5;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.N: expected an integer"));
  doc = base_doc();
  doc["n"] = 1000000000;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.n: 1000000000 exceeds the limit"));
  doc["n"] = 1e300;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.n:"));
  doc = base_doc();
  doc["terminal"]["j"] = 4;  // N = 3
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.terminal.j"));
  doc["terminal"]["j"] = 0;
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.terminal.j"));
}

TEST(JsonProblemErrors, StageCountNeitherOneNorN) {
  json doc = base_doc(3);
  doc["stages"].erase(0);
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages: expected 1 entry (used for every stage) or N = 3 entries, got 2"));
  doc["stages"] = json::array();
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.stages:"));
}

TEST(JsonProblemErrors, ValidationFailureNamesField) {
  json doc = base_doc();
  doc["R"] = {{-1.0}};
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.R"));
  doc = base_doc();
  doc["Qt"][0][1] = 0.5;  // not symmetric
  EXPECT_THAT(problem_error(doc), HasSubstr("problem.Qt:"));
}

TEST(JsonFiles, ReadProblemFileAndPathInMessages) {
  const Problem p = small_problem(2);
  const TempFile good(problem_to_json(p));
  expect_same_problem(p, read_problem_file(good.path.string()));

  json doc = base_doc(2);
  doc["A"][0].erase(0);
  const TempFile bad(doc.dump());
  const std::string msg = error_of([&] { (void)read_problem_file(bad.path.string()); });
  EXPECT_THAT(msg, HasSubstr(bad.path.string() + ": problem.A: row 0 has 1 entries, expected 2"));

  const std::string missing = (std::filesystem::temp_directory_path() / "lbmpc_no_such_file.json").string();
  EXPECT_THAT(error_of([&] { (void)read_problem_file(missing); }), HasSubstr(missing));
  EXPECT_THAT(error_of([&] { (void)read_text_file(missing); }), HasSubstr(missing));
  EXPECT_THAT(error_of([&] { (void)read_step_file(missing, p.dims); }), HasSubstr(missing));
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_THAT(error_of([&] { (void)read_problem_file(dir); }), HasSubstr(dir));
}

// ---- steps ----

Dimensions step_dims() { return Dimensions::uniform(2, 1, 3, 4, 2, 2, 3); }

std::string step_error(const std::string& text) {
  const std::string msg = error_of([&] { (void)step_from_json(text, step_dims()); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  return msg;
}

TEST(JsonStep, SingleReferenceAndDefaults) {
  const StepData s = step_from_json(R"({"x_hat": [1, -2], "xstar": [0.5, 0.25]})", step_dims());
  EXPECT_TRUE(same(s.x_hat, Eigen::Vector2d(1, -2)));
  EXPECT_TRUE(same(s.L, Eigen::MatrixXd::Zero(2, 2)));
  EXPECT_TRUE(same(s.M, Eigen::MatrixXd::Zero(2, 1)));
  EXPECT_TRUE(same(s.t, Eigen::VectorXd::Zero(2)));
  ASSERT_EQ(s.xstar.rows(), 2);
  ASSERT_EQ(s.xstar.cols(), 3);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same(s.xstar.col(i), Eigen::Vector2d(0.5, 0.25)));
  EXPECT_FALSE(s.has_ustar);
}

TEST(JsonStep, PerStageReferencesAndUstar) {
  const StepData s = step_from_json(
      R"({"x_hat": [1, 2], "L": [[0.1, 0], [0, 0.2]], "M": [[0.01], [0.02]], "t": [1e-3, 2e-3],
          "xstar": [[1, 2], [3, 4], [5, 6]], "ustar": [[7], [8], [9]]})",
      step_dims());
  EXPECT_EQ(s.xstar(1, 2), 6.0);  // column = stage
  EXPECT_EQ(s.xstar(0, 1), 3.0);
  EXPECT_EQ(s.L(1, 1), 0.2);
  EXPECT_EQ(s.M(1, 0), 0.02);
  ASSERT_TRUE(s.has_ustar);
  EXPECT_TRUE(same(s.ustar, Eigen::RowVector3d(7, 8, 9)));
  const StepData c = step_from_json(R"({"x_hat": [1, 2], "xstar": [0, 0], "ustar": [4]})", step_dims());
  ASSERT_TRUE(c.has_ustar);
  EXPECT_TRUE(same(c.ustar, Eigen::RowVector3d(4, 4, 4)));
}

TEST(JsonStep, RoundTripIsExact) {
  for (const bool with_ustar : {false, true}) {
    SCOPED_TRACE(with_ustar ? "with ustar" : "without ustar");
    StepData s = StepData::zeros(step_dims());
    s.x_hat << 1.0 / 3.0, -2e-310;
    s.L << 0.1, 0.2, 0.3, 1e-17;
    s.M << 0.001, -0.0;
    s.t << 1e-5, 8e-4;
    s.xstar << 1, 2, 3, 4.5, 5.5, 6.5;
    s.has_ustar = with_ustar;
    s.ustar << 0.7, 0.8, 0.9;
    const std::string text = step_to_json(s);
    EXPECT_EQ(json::parse(text).contains("ustar"), with_ustar);
    const StepData r = step_from_json(text, step_dims());
    EXPECT_TRUE(same(r.x_hat, s.x_hat));
    EXPECT_TRUE(same(r.L, s.L));
    EXPECT_TRUE(same(r.M, s.M));
    EXPECT_TRUE(same(r.t, s.t));
    EXPECT_TRUE(same(r.xstar, s.xstar));
    EXPECT_EQ(r.has_ustar, with_ustar);
    if (with_ustar) {
      EXPECT_TRUE(same(r.ustar, s.ustar));
    }
  }
}

TEST(JsonStepErrors, NamedFields) {
  EXPECT_THAT(step_error(R"({"x_hat": [1], "xstar": [0, 0]})"), HasSubstr("step.x_hat: expected 2 entries, got 1"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [[0, 0], [0, 0]]})"),
              HasSubstr("step.xstar: expected 1 vector or 3 vectors (one per stage), got 2 vectors"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [[0, 0], [0], [0, 0]]})"),
              HasSubstr("step.xstar[1]: expected 2 entries, got 1"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [[0, 0], 1, [0, 0]]})"), HasSubstr("step.xstar[1]"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2]})"), HasSubstr("step: missing key \"xstar\""));
  EXPECT_THAT(step_error(R"({"xstar": [1, 2]})"), HasSubstr("step: missing key \"x_hat\""));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0], "L": [[0, 0], [0]]})"),
              HasSubstr("step.L: row 1 has 1 entries, expected 2"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0], "M": [[0, 0], [0, 0]]})"),
              HasSubstr("step.M: row 0 has 2 entries, expected 1"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0], "t": [1e400, 0]})"),
              HasSubstr("step.t[0]: not a finite number"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0], "ustar": "zero"})"),
              HasSubstr("step.ustar: expected an array, got string"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0], "ustar": [1, 2]})"),
              HasSubstr("step.ustar: expected 1 entries, got 2"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, true], "xstar": [0, 0]})"), HasSubstr("step.x_hat[1]: expected a number, got boolean"));
  EXPECT_THAT(step_error(R"({"x_hat": [1, 2], "xstar": [0, 0)"), HasSubstr("step: invalid JSON at byte"));
  EXPECT_THAT(step_error("null"), HasSubstr("step: expected a JSON object"));
}

TEST(JsonStepErrors, FileMessagesCarryPath) {
  const TempFile bad(R"({"x_hat": [1, 2, 3], "xstar": [0, 0]})");
  EXPECT_THAT(error_of([&] { (void)read_step_file(bad.path.string(), step_dims()); }),
              HasSubstr(bad.path.string() + ": step.x_hat: expected 2 entries, got 3"));
  const TempFile good(R"({"x_hat": [1, 2], "xstar": [0, 0]})");
  EXPECT_EQ(read_step_file(good.path.string(), step_dims()).x_hat[1], 2.0);
}

// ---- solution ----

TEST(JsonSolution, KeysShapesAndNonFinite) {
  const int n = 2, m = 1, N = 3;
  Solution sol;
  sol.c = Eigen::MatrixXd::Constant(m, N, 0.5);
  sol.u = Eigen::MatrixXd::Constant(m, N, 0.25);
  sol.u(0, 0) = -0.125;
  sol.theta = Eigen::VectorXd::Constant(m, 2.0);
  sol.xt = Eigen::MatrixXd::Constant(n, N, 1.0);
  sol.xb = Eigen::MatrixXd::Constant(n, N, -1.0);
  sol.xb(1, 2) = 7.0;
  sol.objective = 1.0 / 3.0;
  SolveInfo info;
  info.status = SolveStatus::Solved;
  info.iterations = 12;
  info.primal_residual = 1e-9;
  info.dual_residual = std::numeric_limits<double>::quiet_NaN();
  info.solve_time_us = 42.5;

  const json doc = json::parse(solution_to_json(sol, info));
  std::set<std::string> keys;
  for (auto it = doc.begin(); it != doc.end(); ++it) keys.insert(it.key());
  EXPECT_EQ(keys, (std::set<std::string>{"status", "iterations", "u0", "c", "theta", "objective", "solve_time_us",
                                         "xt", "xb", "primal_residual", "dual_residual"}));
  EXPECT_EQ(doc["status"], "solved");
  EXPECT_EQ(doc["iterations"], 12);
  EXPECT_EQ(doc["u0"], json::array({-0.125}));
  ASSERT_EQ(doc["c"].size(), 3u);
  EXPECT_EQ(doc["c"][0].size(), 1u);
  ASSERT_EQ(doc["xt"].size(), 3u);
  EXPECT_EQ(doc["xt"][2].size(), 2u);
  ASSERT_EQ(doc["xb"].size(), 3u);
  EXPECT_EQ(doc["xb"][2][1], 7.0);  // stage 2, component 1
  EXPECT_EQ(doc["theta"], json::array({2.0}));
  EXPECT_EQ(doc["objective"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(doc["solve_time_us"].get<double>(), 42.5);
  EXPECT_TRUE(doc["dual_residual"].is_null());

  info.status = SolveStatus::MaxIterations;
  EXPECT_EQ(json::parse(solution_to_json(sol, info))["status"], "max_iterations");
}

TEST(JsonSolution, EmptySolutionDoesNotCrash) {
  const json doc = json::parse(solution_to_json(Solution{}, SolveInfo{}));
  EXPECT_EQ(doc["status"], "not_run");
  EXPECT_TRUE(doc["u0"].empty());
}

// ---- step records (JSONL, --record) ----

// A step whose every entry is a random double of any exponent: a writer printing fewer than the
// shortest round-trip digits, or a reader that rounds, changes at least one of them.
StepData random_record_step(std::mt19937_64& rng, bool with_ustar) {
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  const auto fill = [&](auto& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = std::ldexp(mantissa(rng), exponent(rng));
  };
  StepData s = StepData::zeros(step_dims());
  fill(s.x_hat);
  fill(s.L);
  fill(s.M);
  fill(s.t);
  fill(s.xstar);
  s.has_ustar = with_ustar;
  if (with_ustar) fill(s.ustar);
  s.x_hat(0) = 1.0 / 3.0;
  s.t(1) = -0.0;
  s.L(0, 1) = 5e-324;  // the smallest subnormal
  return s;
}

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

std::string records_error(const std::string& text, const Dimensions& dims = step_dims()) {
  const TempFile file(text);
  std::string msg = error_of([&] { (void)read_step_records(file.path.string(), dims); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
  EXPECT_THAT(msg, HasSubstr(file.path.string() + ": ")) << "the file is not named";
  return msg;
}

TEST(StepRecords, JsonlRoundTripIsExactToTheLastBit) {
  std::mt19937_64 rng(7);
  std::vector<StepData> written;
  std::string text;
  for (int k = 0; k < 40; ++k) {
    written.push_back(random_record_step(rng, k % 3 == 0));
    const std::string line = step_record_to_json(written.back(), 100 + k);
    ASSERT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(json::parse(line).at("k"), 100 + k);
    EXPECT_EQ(json::parse(line).contains("ustar"), k % 3 == 0);
    text += line + (k == 5 ? "\n\n  \r\n" : "\n");  // blank lines are skipped
  }
  const TempFile file(text);
  std::vector<int> k;
  const std::vector<StepData> read = read_step_records(file.path.string(), step_dims(), &k);
  ASSERT_EQ(read.size(), written.size());
  ASSERT_EQ(k.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    EXPECT_EQ(k[i], 100 + static_cast<int>(i));
    EXPECT_TRUE(same_bits(read[i].x_hat, written[i].x_hat));
    EXPECT_TRUE(same_bits(read[i].L, written[i].L));
    EXPECT_TRUE(same_bits(read[i].M, written[i].M));
    EXPECT_TRUE(same_bits(read[i].t, written[i].t));
    EXPECT_TRUE(same_bits(read[i].xstar, written[i].xstar));
    EXPECT_EQ(read[i].has_ustar, written[i].has_ustar);
    if (written[i].has_ustar) {
      EXPECT_TRUE(same_bits(read[i].ustar, written[i].ustar));
    }
  }
  EXPECT_EQ(recorded_horizon(file.path.string()), 3);
}

TEST(StepRecords, AHandWrittenRecordNeedsNeitherKNorTheOracle) {
  const TempFile file("{\"x_hat\": [1, 2], \"xstar\": [0, 0]}\n{\"x_hat\": [3, 4], \"xstar\": [0, 0]}");
  std::vector<int> k;
  const auto steps = read_step_records(file.path.string(), step_dims(), &k);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(k, (std::vector<int>{0, 1}));  // no "k": the position in the file
  EXPECT_EQ(steps[1].x_hat(1), 4.0);
  // One xstar for every stage does not say which horizon was flown.
  EXPECT_THAT(error_of([&] { (void)recorded_horizon(file.path.string()); }), HasSubstr("line 1: step.xstar"));
}

TEST(StepRecords, MalformedLinesAreNamedByLineAndField) {
  std::mt19937_64 rng(3);
  const std::string good = step_record_to_json(random_record_step(rng, false), 0) + "\n";
  const auto with_line3 = [&](const std::string& bad) { return good + "\n" + bad + "\n" + good; };
  EXPECT_THAT(records_error(with_line3(R"({"x_hat": [1, 2], "xstar": [0, 0)")),
              AllOf(HasSubstr(": line 3: step: invalid JSON at byte"), Not(HasSubstr("line 1,"))));
  EXPECT_THAT(records_error(with_line3(R"({"xstar": [0, 0]})")), HasSubstr(": line 3: step: missing key \"x_hat\""));
  EXPECT_THAT(records_error(with_line3(R"({"x_hat": [1, 2, 3], "xstar": [0, 0]})")),
              HasSubstr(": line 3: step.x_hat: expected 2 entries, got 3"));
  EXPECT_THAT(records_error(with_line3(R"({"x_hat": [1, 2], "xstar": [0, 0], "L": [[0, 0], [0]]})")),
              HasSubstr(": line 3: step.L: row 1 has 1 entries, expected 2"));
  // A NaN is written as null, an overflow is not a double: both are named, not read as numbers.
  EXPECT_THAT(records_error(with_line3(R"({"x_hat": [null, 2], "xstar": [0, 0]})")),
              HasSubstr(": line 3: step.x_hat[0]: expected a number, got null"));
  EXPECT_THAT(records_error(with_line3(R"({"x_hat": [1, 2], "xstar": [0, 0], "t": [0, -1e999]})")),
              HasSubstr(": line 3: step.t[1]: not a finite number"));
  EXPECT_THAT(records_error(with_line3(R"({"k": -1, "x_hat": [1, 2], "xstar": [0, 0]})")),
              HasSubstr(": line 3: step.k: must be >= 0"));
  EXPECT_THAT(records_error(with_line3("[1, 2]")), HasSubstr(": line 3: step: expected a JSON object"));
}

TEST(StepRecords, AnotherHorizonNamesTheExpectedAndTheRecordedN) {
  std::mt19937_64 rng(5);
  const std::string line = step_record_to_json(random_record_step(rng, false), 0);  // N = 3
  const Dimensions five = Dimensions::uniform(2, 1, 5, 4, 2, 2, 3);
  EXPECT_THAT(records_error(line + "\n", five), HasSubstr(": line 1: step.xstar: recorded with horizon N = 3, expected N = 5"));
}

TEST(StepRecords, AnEmptyOrMissingFileIsAnError) {
  EXPECT_THAT(records_error(""), HasSubstr("no step records"));
  EXPECT_THAT(records_error("\n  \n\n"), HasSubstr("no step records"));
  const TempFile empty("");
  EXPECT_THAT(error_of([&] { (void)recorded_horizon(empty.path.string()); }), HasSubstr("no step records"));
  const std::string missing = (std::filesystem::temp_directory_path() / "lbmpc_no_such_record.jsonl").string();
  EXPECT_THAT(error_of([&] { (void)read_step_records(missing, step_dims()); }), HasSubstr(missing + ": cannot open"));
}

}  // namespace
}  // namespace lbmpc

namespace lbmpc {
namespace {

// Soft rows (docs/file-formats.md): indices or "all", one weight each or one for all; written
// back as indices with one weight each, read back exactly.
TEST(JsonSoftRows, ReadWriteAndShorthands) {
  json doc = base_doc(3);
  doc["stages"][1]["soft_x"] = {{"rows", {0, 2}}, {"l1", {10.0, 0.5}}, {"l2", 1.0 / 3.0}};
  doc["stages"][2]["soft_x"] = {{"rows", "all"}, {"l2", 2.0}};
  doc["terminal"]["soft"] = {{"rows", "all"}, {"l1", 7.0}};
  const Problem p = problem_from_json(doc.dump());
  EXPECT_TRUE(p.stages[0].soft_x.empty());
  EXPECT_EQ(p.stages[1].soft_x.rows, (std::vector<int>{0, 2}));
  EXPECT_EQ(p.stages[1].soft_x.l1[1], 0.5);
  EXPECT_EQ(p.stages[1].soft_x.l2[0], 1.0 / 3.0);
  EXPECT_EQ(p.stages[2].soft_x.size(), 4);
  EXPECT_EQ(p.stages[2].soft_x.l1.sum(), 0.0);  // an absent weight is 0
  EXPECT_EQ(p.terminal.soft.size(), 2);         // both terminal rows act on the state
  EXPECT_EQ(p.soft_row_count(), 8);
  const std::string text = problem_to_json(p);
  const Problem q = problem_from_json(text);
  EXPECT_EQ(problem_to_json(q), text);
  EXPECT_EQ(q.stages[1].soft_x.rows, p.stages[1].soft_x.rows);
  EXPECT_TRUE(same(q.stages[1].soft_x.l2, p.stages[1].soft_x.l2));
  EXPECT_TRUE(same(q.terminal.soft.l1, p.terminal.soft.l1));
  // a hard problem writes no soft keys (files and results stay as they were)
  EXPECT_THAT(problem_to_json(small_problem(3)), Not(HasSubstr("soft")));
}

TEST(JsonSoftRows, TheTerminalAllLeavesTheRowsOnThetaHard) {
  json doc = base_doc(2);
  doc["terminal"]["F_xTheta"] = {{1.0, 0.0}, {0.0, 0.0}};
  doc["terminal"]["soft"] = {{"rows", "all"}, {"l1", 1.0}};
  const Problem p = problem_from_json(doc.dump());
  EXPECT_EQ(p.terminal.soft.rows, (std::vector<int>{0}));
  doc["terminal"]["soft"]["rows"] = {1};  // named by hand: refused
  EXPECT_THAT(problem_error(doc), AllOf(HasSubstr("problem.terminal.soft.rows[0]"), HasSubstr("theta alone")));
}

TEST(JsonSoftRowsErrors, NamedFields) {
  const auto error_with = [](const json& soft, int stage = 1) {
    json doc = base_doc(3);
    doc["stages"][stage]["soft_x"] = soft;
    return problem_error(doc);
  };
  EXPECT_THAT(error_with({{"rows", {0}}, {"l1", -1.0}}), AllOf(HasSubstr("problem.stages[1].soft_x.l1[0]"), HasSubstr(">= 0")));
  EXPECT_THAT(error_with({{"rows", {1}}, {"l1", 0.0}, {"l2", 0.0}}),
              AllOf(HasSubstr("problem.stages[1].soft_x[0]"), HasSubstr("both weights 0")));
  EXPECT_THAT(error_with({{"rows", {0}}}), AllOf(HasSubstr("problem.stages[1].soft_x"), HasSubstr("l1")));
  EXPECT_THAT(error_with({{"rows", {4}}, {"l1", 1.0}}), HasSubstr("problem.stages[1].soft_x.rows[0]"));
  EXPECT_THAT(error_with({{"rows", {2, 1}}, {"l1", 1.0}}), AllOf(HasSubstr("soft_x.rows[1]"), HasSubstr("increasing")));
  EXPECT_THAT(error_with({{"rows", {0, 1}}, {"l1", {1.0}}}), HasSubstr("problem.stages[1].soft_x.l1: expected 2 entries"));
  EXPECT_THAT(error_with({{"rows", "some"}, {"l1", 1.0}}), HasSubstr("problem.stages[1].soft_x.rows"));
  EXPECT_THAT(error_with({{"rows", {0}}, {"l2", "x"}}), HasSubstr("problem.stages[1].soft_x.l2"));
  EXPECT_THAT(error_with(json::array()), HasSubstr("problem.stages[1].soft_x: expected an object"));
  // NaN is no JSON; 1e400 overflows
  EXPECT_THAT(problem_error(std::string(R"({"format":"lbmpc-problem","version":1,"n":1,"m":1,"N":1,"A":[[1]],"B":[[1]],"s":[0],"K":[[0]],
    "Qt":[[1]],"Qtf":[[1]],"R":[[1]],"stages":[{"Fx":[[1]],"fx":[1],"Fu":[[1]],"fu":[1],"soft_x":{"rows":[0],"l1":1e400}}],
    "terminal":{"F_xTheta":[[1]],"F_theta":[[1]],"f_xTheta":[1],"j":1}})")),
              HasSubstr("soft_x.l1"));
}

TEST(JsonSolution, SoftRowsCarryTheirSlacks) {
  Solution sol;
  sol.u = Eigen::MatrixXd::Zero(1, 2);
  sol.c = sol.u;
  sol.theta = Eigen::VectorXd::Zero(1);
  sol.xt = sol.xb = Eigen::MatrixXd::Zero(2, 2);
  SolveInfo info;
  info.status = SolveStatus::Solved;
  EXPECT_FALSE(json::parse(solution_to_json(sol, info)).contains("slack"));  // no soft rows: as before
  sol.slack = Eigen::Vector3d(0.0, 0.25, 0.0);
  info.max_slack = 0.25;
  info.softened = true;
  const json doc = json::parse(solution_to_json(sol, info));
  EXPECT_EQ(doc.at("slack").size(), 3u);
  EXPECT_EQ(doc.at("max_slack").get<double>(), 0.25);
  EXPECT_TRUE(doc.at("softened").get<bool>());
}

}  // namespace
}  // namespace lbmpc
