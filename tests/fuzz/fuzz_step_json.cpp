// libFuzzer target: lbmpc::step_from_json for fixed small dimensions (those of
// tests/data/ref_random_14.json: n=4, m=3, N=5), so the seeds from that file parse.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "lbmpc/io.hpp"

namespace {
[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_step_json: %s: %s\n", what, detail.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const lbmpc::Dimensions dims = lbmpc::Dimensions::uniform(4, 3, 5, 4, 4, 10, 5);
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lbmpc::StepData s = lbmpc::step_from_json(text, dims);
    if (const lbmpc::Error e = s.validate(dims); !e.ok()) bug("parsed step does not validate", e.message);
  } catch (const lbmpc::InputError& e) {
    const std::string msg = e.what();
    if (msg.empty() || msg.find_first_of("\n\r") != std::string::npos) bug("InputError message not one line", msg);
  } catch (const std::exception& e) {
    bug("exception other than InputError", e.what());
  }
  return 0;
}
