#pragma once
// --record FILE.jsonl of scenario, soak and simulate: every step the loop solves, one JSON record
// per line (docs/file-formats.md), for `lbmpc bench --replay`. Header-only: the CLI's source list
// lives in the top-level CMakeLists.txt.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include "lbmpc/error.hpp"
#include "lbmpc/io.hpp"

namespace lbmpc::cli {

/// Writes the steps of a loop to a JSONL file as the loop runs.
class StepRecorder {
 public:
  /// Opens (truncates) `path`; InputError naming it if it cannot, so a bad path fails before the
  /// loop has spent any time.
  explicit StepRecorder(std::string path) : path_(std::move(path)) {
    errno = 0;
    out_.open(path_, std::ios::binary | std::ios::trunc);
    if (!out_) {
      const int err = errno;
      throw InputError("--record: cannot write '" + path_ + "'" + (err ? std::string(": ") + std::strerror(err) : ""));
    }
  }
  /// Appends step k (the loops' on_step_data hook).
  void write(int k, const StepData& step) { out_ << step_record_to_json(step, k) << '\n'; }
  /// Flushes and closes; InputError naming the path if a write failed (a full disk, say).
  void finish() {
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    if (!ok || out_.fail()) throw InputError("--record: writing '" + path_ + "' failed");
  }
  /// The file written.
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

/// Registers --record FILE.jsonl on `app`.
inline void add_record_option(CLI::App& app, std::string& path) {
  app.add_option("--record", path,
                 "write every step's data (x_hat, oracle, references) to this JSONL file, one line per step, "
                 "for lbmpc bench --replay");
}

/// A recorder for --record's value (null when it was not given) and the hook that feeds it.
inline std::shared_ptr<StepRecorder> open_recorder(const std::string& path) {
  return path.empty() ? nullptr : std::make_shared<StepRecorder>(path);
}
/// The on_step_data hook of a loop: writes to `recorder`, or nothing when it is null.
inline std::function<void(int, const StepData&)> record_hook(const std::shared_ptr<StepRecorder>& recorder) {
  if (!recorder) return {};
  return [recorder](int k, const StepData& step) { recorder->write(k, step); };
}
/// Closes the recorder, if any (after the loop).
inline void finish_recording(const std::shared_ptr<StepRecorder>& recorder) {
  if (recorder) recorder->finish();
}

}  // namespace lbmpc::cli
