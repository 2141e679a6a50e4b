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

TEST(DesignSpec, FileErrorsNameThePath) {
  const std::string msg = test::error_of([] { (void)read_design_spec_file("/nonexistent/spec.json"); });
  EXPECT_NE(msg.find("/nonexistent/spec.json"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lbmpc::design
