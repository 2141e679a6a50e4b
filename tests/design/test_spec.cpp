// Bad design specs: one-line InputError naming the field.
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>

#include "lbmpc/design/design.hpp"
#include "lbmpc/io.hpp"
#include "support/input_error.hpp"

namespace lbmpc::design {
namespace {

using json = nlohmann::json;

json example() { return json::parse(read_text_file(std::string(LBMPC_SOURCE_DIR) + "/examples/quadrotor.design.json")); }

std::string error_after(const std::function<void(json&)>& edit) {
  json spec = example();
  edit(spec);
  const std::string msg = test::error_of([&] { (void)design_problem(design_spec_from_json(spec.dump()), 5); });
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  return msg;
}

#define EXPECT_MESSAGE(edit, text)                                 \
  do {                                                             \
    const std::string m_ = error_after(edit);                      \
    EXPECT_NE(m_.find(text), std::string::npos) << m_;             \
  } while (false)

TEST(DesignSpec, TheExampleIsValid) {
  const DesignSpec spec = design_spec_from_json(example().dump());
  EXPECT_EQ(spec.A.rows(), 10);
  EXPECT_EQ(spec.R_scale, 8);
  EXPECT_EQ(spec.terminal_gain_R_scale, 100);
  EXPECT_EQ(spec.terminal_weight, TerminalWeight::ClosedLoopDare);
  EXPECT_EQ(spec.X.rows(), 20);
  EXPECT_EQ(spec.U.rows(), 6);
}

// The Octave interface writes a 1 x 1 matrix as a number, a column as a flat array and a row as
// one row [[...]]: these read as the matrices they stand for, and a vector may be a row too.
TEST(DesignSpec, NumbersFlatColumnsAndOneRowVectorsReadAsTheirMatrices) {
  const json nested = json::parse(read_text_file(std::string(LBMPC_SOURCE_DIR) + "/examples/systems/double_integrator.design.json"));
  json flat = nested;
  flat["model"]["B"] = json::array({0.005, 0.1});    // 2 x 1, a column
  flat["weights"]["Q"] = json::parse("[[1.0, 1.0]]");  // the diagonal as a row
  flat["weights"]["R"] = 1.0;                        // 1 x 1
  flat["constraints"]["disturbance"]["lower"] = json::parse("[[-0.002, -0.02]]");  // a vector as a row
  flat["constraints"]["input"]["lower"] = -1.0;      // a 1-vector
  flat["constraints"]["input"]["upper"] = 1.0;
  const DesignSpec a = design_spec_from_json(nested.dump());
  const DesignSpec b = design_spec_from_json(flat.dump());
  EXPECT_EQ(a.B, b.B);
  EXPECT_EQ(a.Q, b.Q);
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.w_lower, b.w_lower);
  EXPECT_EQ(a.U.H, b.U.H);
  EXPECT_EQ(a.U.h, b.U.h);
  // a scalar system: every matrix a number, an unbounded bound null
  const json scalar = json::parse(R"({"model": {"A": 0.9, "B": 0.5}, "weights": {"Q": 1, "R": 0.1},
    "constraints": {"state": {"lower": null, "upper": 3}, "input": {"lower": -1, "upper": 1},
                    "disturbance": {"lower": -0.01, "upper": 0.01}}, "horizon": 5})");
  const DesignSpec c = design_spec_from_json(scalar.dump());
  EXPECT_EQ(c.A.rows(), 1);
  EXPECT_EQ(c.B(0, 0), 0.5);
  EXPECT_EQ(c.X.rows(), 1);  // the unbounded lower bound adds no row
  EXPECT_NO_THROW((void)design_problem(c, 5));
  // ambiguous or wrong: still errors naming the field
  json bad = nested;
  bad["model"]["A"] = json::array({1.0, 0.1});  // square, but from a flat array of 2?
  EXPECT_NE(test::error_of([&] { (void)design_spec_from_json(bad.dump()); }).find("model.A"), std::string::npos);
  bad = nested;
  bad["model"]["B"] = json::array({0.005, 0.1, 0.2});
  EXPECT_NE(test::error_of([&] { (void)design_spec_from_json(bad.dump()); }).find("model.B"), std::string::npos);
  // orientation is kept: a row where B (2 x 1) needs a column, a column where C (1 x 2) needs a row
  bad = nested;
  bad["model"]["B"] = json::parse("[[0.005, 0.1]]");
  EXPECT_NE(test::error_of([&] { (void)design_spec_from_json(bad.dump()); }).find("model.B"), std::string::npos);
  bad = nested;
  bad["model"]["C"] = json::array({1.0, 0.0});
  EXPECT_NE(test::error_of([&] { (void)design_spec_from_json(bad.dump()); }).find("model.C"), std::string::npos);
}

TEST(DesignSpec, ErrorsNameTheField) {
  EXPECT_MESSAGE([](json& s) { s["model"].erase("B"); }, "model: missing key \"B\"");
  EXPECT_MESSAGE([](json& s) { s.erase("constraints"); }, "missing key \"constraints\"");
  EXPECT_MESSAGE([](json& s) { s["model"]["s"] = json::array({1, 2}); }, "model.s: expected 10 entries, got 2");
  EXPECT_MESSAGE([](json& s) { s["model"]["A"][3] = json::array({1, 2}); }, "model.A: row 3 has 2 entries");
  EXPECT_MESSAGE([](json& s) { s["weights"]["Q"][2] = "x"; }, "weights.Q[2]: expected a number");
  EXPECT_MESSAGE([](json& s) { s["weights"]["R"] = json::array({1, -1, 0.1}); }, "weights.R: not positive definite");
  EXPECT_MESSAGE([](json& s) { s["weights"]["R_scale"] = 0; }, "weights.R_scale");
  EXPECT_MESSAGE([](json& s) { s["weights"]["terminal_weight"] = "lyap"; }, "weights.terminal_weight");
  EXPECT_MESSAGE([](json& s) { s["constraints"]["state"]["upper"][0] = -3; }, "constraints.state.lower[0]: above upper");
  EXPECT_MESSAGE([](json& s) { s["constraints"]["input"].erase("upper"); }, "constraints.input: missing key \"upper\"");
  EXPECT_MESSAGE([](json& s) { s["constraints"]["disturbance"]["lower"] = json::array({0}); }, "constraints.disturbance.lower");
  EXPECT_MESSAGE([](json& s) { s["terminal"]["set"] = "best"; }, "terminal.set");
  EXPECT_MESSAGE([](json& s) { s["terminal"]["stage"] = 9; }, "terminal.stage");
  EXPECT_MESSAGE([](json& s) { s["terminal"]["max_iterations"] = 0; }, "terminal.max_iterations");
  EXPECT_MESSAGE([](json& s) { s["terminal"]["theta_basis"]["Lambda"][1][0] = 0.3; }, "terminal.theta_basis");
  // unstabilisable: the thrust column removed from B leaves the altitude double integrator alone
  EXPECT_MESSAGE([](json& s) { for (auto& row : s["model"]["B"]) row[2] = 0; }, "not stabilisable");
  // a non-finite number cannot be written in JSON; 1e400 overflows
  const std::string overflow = test::error_of([] { (void)design_spec_from_json("{\"model\": {\"A\": [[1e400]]}}"); });
  EXPECT_NE(overflow.find("spec"), std::string::npos) << overflow;
}

TEST(DesignSpec, SoftErrorsNameTheField) {
  const auto soft_error = [](const json& soft) {
    return error_after([&](json& s) { s["soft"] = soft; });
  };
  EXPECT_NE(soft_error({{"l1", -1}}).find("soft.l1"), std::string::npos);
  EXPECT_NE(soft_error({{"l1", "some"}}).find("soft.l1"), std::string::npos);
  EXPECT_NE(soft_error({{"l2", -0.5}}).find("soft.l2"), std::string::npos);
  EXPECT_NE(soft_error({{"l1", 0}, {"l2", 0}}).find("soft"), std::string::npos);
  EXPECT_NE(soft_error({{"state", false}, {"terminal", false}}).find("soft"), std::string::npos);
  EXPECT_NE(soft_error({{"state", 1}}).find("soft.state"), std::string::npos);
  EXPECT_NE(soft_error({{"margin", 0.5}}).find("soft.margin"), std::string::npos);
  EXPECT_NE(soft_error({{"samples", 0}}).find("soft.samples"), std::string::npos);
  EXPECT_NE(soft_error(json::array()).find("soft"), std::string::npos);
  json off = example();
  off["soft"] = false;
  EXPECT_FALSE(design_spec_from_json(off.dump()).soft.has_value());
}

TEST(DesignSpec, FileErrorsNameThePath) {
  const std::string msg = test::error_of([] { (void)read_design_spec_file("/nonexistent/spec.json"); });
  EXPECT_NE(msg.find("/nonexistent/spec.json"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lbmpc::design
