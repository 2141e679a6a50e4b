// JSON problem, step and solution files and JSONL step records (docs/file-formats.md). Readers report every defect as a
// one-line InputError naming the field, e.g. "problem.stages[3].Fx: row 2 has 9 entries, expected
// 10"; no nlohmann exception escapes. Unknown keys are ignored so newer files stay readable.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detail/json_fields.hpp"
#include "lbmpc/io.hpp"

namespace lbmpc {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using namespace detail::json_fields;

// Sizes above this are refused before anything is allocated, so a hostile file cannot ask for
// terabytes with a single number.
constexpr std::int64_t kMaxDimension = 100000;
// The single-stage form is expanded to N copies; this bounds what one small file can make us
// allocate (8 bytes per entry).
constexpr std::int64_t kMaxExpandedEntries = 100'000'000;

// Records where a parse stopped: nlohmann's own errors give a byte offset but not the field, and
// a number overflow such as 1e400 is an error at parse time, not an inf we could find later.
// Only run after json::parse has failed, so the normal path pays nothing for it.
class PathTracker {
 public:
  bool null() { return value(); }
  bool boolean(bool) { return value(); }
  bool number_integer(json::number_integer_t) { return value(); }
  bool number_unsigned(json::number_unsigned_t) { return value(); }
  bool number_float(json::number_float_t, const json::string_t&) { return value(); }
  bool string(json::string_t&) { return value(); }
  bool binary(json::binary_t&) { return value(); }
  bool start_object(std::size_t) {
    value();
    frames_.push_back({false, 0, {}});
    return true;
  }
  bool key(json::string_t& k) {
    frames_.back().key = k;
    return true;
  }
  bool end_object() { return pop(); }
  bool start_array(std::size_t) {
    value();
    frames_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() { return pop(); }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& ex) {
    position_ = position;
    token_ = token;
    id_ = ex.id;
    what_ = ex.what();
    // The element being parsed has not been counted yet in the innermost array; the enclosing
    // arrays have counted the container they are in.
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      const Frame& fr = frames_[f];
      if (fr.array) {
        const bool innermost = f + 1 == frames_.size();
        const std::size_t i = innermost ? fr.count : (fr.count == 0 ? 0 : fr.count - 1);
        path_ += "[" + std::to_string(i) + "]";
      } else if (!fr.key.empty()) {
        path_ += "." + fr.key;
      }
    }
    // A hostile file nested a million levels deep would otherwise make a megabyte-long message.
    if (path_.size() > 160) path_ = path_.substr(0, 160) + "...";
    return false;
  }

  std::size_t position_ = 0;
  std::string token_, what_, path_;
  int id_ = 0;

 private:
  struct Frame {
    bool array;
    std::size_t count;
    std::string key;
  };
  bool value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().count;
    return true;
  }
  bool pop() {
    if (!frames_.empty()) frames_.pop_back();
    return true;
  }
  std::vector<Frame> frames_;
};

// "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..." -> the part
// after the last location prefix, which is the useful bit.
std::string strip_nlohmann_prefix(std::string msg) {
  if (!msg.empty() && msg.front() == '[') {
    const auto close = msg.find("] ");
    if (close != std::string::npos) msg.erase(0, close + 2);
  }
  if (msg.rfind("parse error", 0) == 0) {
    const auto colon = msg.find(": ");
    if (colon != std::string::npos) msg.erase(0, colon + 2);
  }
  return msg;
}

// `with_line`: false for a record, which is one line of its file (the caller names that line).
json parse_text(const std::string& text, const std::string& root, bool with_line = true) {
  try {
    return json::parse(text);
  } catch (const json::exception& original) {
    PathTracker tracker;
    try {
      json::sax_parse(text, &tracker);
    } catch (const std::exception&) {
      // The tracker never throws; anything here is nlohmann internals, report what we have.
    }
    if (tracker.what_.empty()) tracker.what_ = original.what();
    if (tracker.id_ == 406)  // number overflow: a finite JSON literal that does not fit a double
      fail(root + tracker.path_ + ": not a finite number ('" + tracker.token_ + "')");
    std::size_t line = 1, column = 1;
    const std::size_t end = std::min(tracker.position_, text.size());
    for (std::size_t i = 0; i + 1 < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string where = with_line ? "line " + std::to_string(line) + ", column " + std::to_string(column)
                                  : "column " + std::to_string(column);
    if (!tracker.path_.empty()) where += ", near " + root + tracker.path_;
    fail(root + ": invalid JSON at byte " + std::to_string(tracker.position_) + " (" + where +
         "): " + strip_nlohmann_prefix(tracker.what_));
  }
}

// An integer in [lo, hi]; accepts 3.0 but not 2.5 or "3".
std::int64_t read_integer(const json& v, const std::string& path, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number()) fail(path + ": expected an integer, got " + v.type_name());
  std::int64_t k = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) fail(path + ": " + std::to_string(u) + " exceeds the limit " + std::to_string(hi));
    k = static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    k = v.get<std::int64_t>();
  } else {
    const double x = v.get<double>();
    if (!std::isfinite(x) || std::floor(x) != x) fail(path + ": expected an integer, got " + v.dump());
    if (x > static_cast<double>(hi)) fail(path + ": " + v.dump() + " exceeds the limit " + std::to_string(hi));
    if (x < static_cast<double>(lo)) fail(path + ": must be >= " + std::to_string(lo) + ", got " + v.dump());
    k = static_cast<std::int64_t>(x);
  }
  if (k < lo) fail(path + ": must be >= " + std::to_string(lo) + ", got " + std::to_string(k));
  if (k > hi) fail(path + ": " + std::to_string(k) + " exceeds the limit " + std::to_string(hi));
  return k;
}

int read_dimension(const json& obj, const char* key, const std::string& root) {
  return static_cast<int>(read_integer(require(obj, key, root), root + "." + key, 1, kMaxDimension));
}

Eigen::VectorXd read_vector(const json& v, const std::string& path, Eigen::Index size) {
  require_array(v, path, "an array of numbers");
  if (static_cast<Eigen::Index>(v.size()) != size)
    fail(path + ": expected " + std::to_string(size) + " entries, got " + std::to_string(v.size()));
  Eigen::VectorXd x(size);
  for (Eigen::Index i = 0; i < size; ++i) x[i] = read_number(v[static_cast<std::size_t>(i)], index_path(path, static_cast<std::size_t>(i)));
  return x;
}

// Row-major list of rows. rows < 0: any count (stage constraints, whose row count defines lx/lu).
// Every row length is checked before allocating, so the allocation is bounded by the text size.
Eigen::MatrixXd read_matrix(const json& v, const std::string& path, Eigen::Index rows, Eigen::Index cols) {
  require_array(v, path, "an array of rows");
  if (rows >= 0 && static_cast<Eigen::Index>(v.size()) != rows)
    fail(path + ": expected " + std::to_string(rows) + " rows, got " + std::to_string(v.size()));
  const auto r = static_cast<Eigen::Index>(v.size());
  for (Eigen::Index i = 0; i < r; ++i) {
    const json& row = v[static_cast<std::size_t>(i)];
    if (!row.is_array())
      fail(index_path(path, static_cast<std::size_t>(i)) + ": expected a row (array of " + std::to_string(cols) +
           " numbers), got " + row.type_name());
    if (static_cast<Eigen::Index>(row.size()) != cols)
      fail(path + ": row " + std::to_string(i) + " has " + std::to_string(row.size()) + " entries, expected " +
           std::to_string(cols));
  }
  Eigen::MatrixXd x(r, cols);
  for (Eigen::Index i = 0; i < r; ++i) {
    const json& row = v[static_cast<std::size_t>(i)];
    const std::string row_path = index_path(path, static_cast<std::size_t>(i));
    for (Eigen::Index c = 0; c < cols; ++c)
      x(i, c) = read_number(row[static_cast<std::size_t>(c)], index_path(row_path, static_cast<std::size_t>(c)));
  }
  return x;
}

// One weight per soft row: a number for all of them, or an array of `count` numbers; absent: 0.
Eigen::VectorXd read_soft_weights(const json& soft, const char* key, const std::string& path, int count) {
  const json* v = optional(soft, key);
  if (!v) return Eigen::VectorXd::Zero(count);
  if (v->is_number()) return Eigen::VectorXd::Constant(count, read_number(*v, path + "." + key));
  return read_vector(*v, path + "." + key, count);
}

// The soft rows of a block of `count` rows (docs/file-formats.md): {"rows": [indices] or "all",
// "l1": number or array, "l2": number or array}. For the terminal set (`terminal` given) "all" is
// every row that acts on the state (a row on theta alone stays hard). Problem::validate checks
// the indices and weights.
SoftRows read_soft(const json& v, const std::string& path, int count, const Eigen::MatrixXd* terminal = nullptr) {
  require_object(v, path);
  SoftRows soft;
  const json& rows = require(v, "rows", path);
  if (rows.is_string()) {
    if (rows.get<std::string>() != "all") fail(path + ".rows: expected an array of row indices or \"all\", got " + rows.dump());
    for (int r = 0; r < count; ++r)
      if (!terminal || terminal->row(r).cwiseAbs().maxCoeff() > 0) soft.rows.push_back(r);
  } else {
    require_array(rows, path + ".rows", "an array of row indices or \"all\"");
    if (static_cast<std::int64_t>(rows.size()) > count)
      fail(path + ".rows: " + std::to_string(rows.size()) + " indices for a block of " + std::to_string(count) + " rows");
    for (std::size_t k = 0; k < rows.size(); ++k)
      soft.rows.push_back(static_cast<int>(read_integer(rows[k], index_path(path + ".rows", k), 0, count > 0 ? count - 1 : 0)));
  }
  if (!optional(v, "l1") && !optional(v, "l2")) fail(path + ": missing key \"l1\" or \"l2\" (the soft rows' weights)");
  soft.l1 = read_soft_weights(v, "l1", path, soft.size());
  soft.l2 = read_soft_weights(v, "l2", path, soft.size());
  return soft;
}

StageConstraints read_stage(const json& v, const std::string& path, int n, int m) {
  require_object(v, path);
  StageConstraints st;
  st.Fx = read_matrix(require(v, "Fx", path), path + ".Fx", -1, n);
  st.fx = read_vector(require(v, "fx", path), path + ".fx", st.Fx.rows());
  st.Fu = read_matrix(require(v, "Fu", path), path + ".Fu", -1, m);
  st.fu = read_vector(require(v, "fu", path), path + ".fu", st.Fu.rows());
  if (const json* soft = optional(v, "soft_x"))
    st.soft_x = read_soft(*soft, path + ".soft_x", static_cast<int>(st.Fx.rows()));
  return st;
}

// A reference given once for all stages, or once per stage; columns of the result are stages.
Eigen::MatrixXd read_references(const json& v, const std::string& path, Eigen::Index size, int N) {
  require_array(v, path, "an array");
  if (v.empty() || !v.front().is_array()) {
    const Eigen::VectorXd x = read_vector(v, path, size);
    return x.replicate(1, N);
  }
  if (static_cast<int>(v.size()) != N)
    fail(path + ": expected 1 vector or " + std::to_string(N) + " vectors (one per stage), got " +
         std::to_string(v.size()) + " vectors");
  Eigen::MatrixXd X(size, N);
  for (int i = 0; i < N; ++i) {
    const json& col = v[static_cast<std::size_t>(i)];
    const std::string p = index_path(path, static_cast<std::size_t>(i));
    if (!col.is_array()) fail(p + ": expected an array of " + std::to_string(size) + " numbers, got " + col.type_name());
    X.col(i) = read_vector(col, p, size);
  }
  return X;
}

// The sizes a step reader allocates; refuse dimensions that did not come from a valid problem.
void check_step_dimensions(const Dimensions& dims, const std::string& root) {
  if (const Error e = dims.validate(); !e.ok()) fail(root + ": invalid problem dimensions: " + e.message);
  if (dims.n > kMaxDimension || dims.m > kMaxDimension || dims.N > kMaxDimension)
    fail(root + ": problem dimensions exceed the limit " + std::to_string(kMaxDimension));
}

// The step object of a parsed document: the one parser of step files and of every record line.
StepData step_from_document(const json& doc, const Dimensions& dims, const std::string& root) {
  if (!doc.is_object()) fail(root + ": expected a JSON object, got " + doc.type_name());
  const int n = dims.n, m = dims.m, N = dims.N;
  StepData s = StepData::zeros(dims);
  s.x_hat = read_vector(require(doc, "x_hat", root), root + ".x_hat", n);
  if (const json* v = optional(doc, "L")) s.L = read_matrix(*v, root + ".L", n, n);
  if (const json* v = optional(doc, "M")) s.M = read_matrix(*v, root + ".M", n, m);
  if (const json* v = optional(doc, "t")) s.t = read_vector(*v, root + ".t", n);
  s.xstar = read_references(require(doc, "xstar", root), root + ".xstar", n, N);
  if (const json* v = optional(doc, "ustar")) {
    s.ustar = read_references(*v, root + ".ustar", m, N);
    s.has_ustar = true;
  }
  if (const Error e = s.validate(dims); !e.ok())
    fail(e.message.rfind(root, 0) == 0 ? e.message : root + "." + e.message);
  return s;
}

// The number of per-stage xstar vectors of a record (0: one vector for all stages, no horizon).
std::size_t record_horizon(const json& doc, const std::string& root) {
  if (!doc.is_object()) fail(root + ": expected a JSON object, got " + doc.type_name());
  const json& xstar = require(doc, "xstar", root);
  require_array(xstar, root + ".xstar", "an array");
  return !xstar.empty() && xstar.front().is_array() ? xstar.size() : 0;
}

// One record line: the step, and its "k" (`fallback` when it has none).
StepData step_record_from_line(const std::string& line, const Dimensions& dims, int fallback, int& k) {
  const std::string root = "step";
  const json doc = parse_text(line, root, false);
  // The generic message ("expected 1 vector or 5 vectors") would hide that the file was recorded
  // at another horizon, the usual mistake.
  const std::size_t recorded = record_horizon(doc, root);
  if (recorded != 0 && recorded != static_cast<std::size_t>(dims.N))
    fail(root + ".xstar: recorded with horizon N = " + std::to_string(recorded) + ", expected N = " +
         std::to_string(dims.N) + " (the problem's)");
  const json* index = optional(doc, "k");
  k = index ? static_cast<int>(read_integer(*index, root + ".k", 0, std::numeric_limits<int>::max())) : fallback;
  return step_from_document(doc, dims, root);
}

bool blank(const std::string& line) {
  return line.find_first_not_of(" \t\r") == std::string::npos;
}

// Opens a file for reading; InputError naming the path (and why) if it cannot.
std::ifstream open_input(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path + ": is a directory, not a file");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    fail(path + ": cannot open file" + (err ? std::string(": ") + std::strerror(err) : std::string()));
  }
  return in;
}

// ---- writing ----

ojson number(double x) { return std::isfinite(x) ? ojson(x) : ojson(nullptr); }

ojson vector_json(const Eigen::Ref<const Eigen::VectorXd>& x) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < x.size(); ++i) a.push_back(number(x[i]));
  return a;
}

ojson matrix_json(const Eigen::MatrixXd& x) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < x.rows(); ++i) a.push_back(vector_json(x.row(i).transpose()));
  return a;
}

// Soft rows as written: the indices and one weight each (the canonical form of the reader's).
ojson soft_json(const SoftRows& soft) {
  ojson o;
  o["rows"] = ojson(soft.rows);
  o["l1"] = vector_json(soft.l1);
  o["l2"] = vector_json(soft.l2);
  return o;
}

// Columns as a list of vectors (one per stage).
ojson columns_json(const Eigen::MatrixXd& x) {
  ojson a = ojson::array();
  for (Eigen::Index i = 0; i < x.cols(); ++i) a.push_back(vector_json(x.col(i)));
  return a;
}

// The step file's members in its order, after whatever `doc` already holds.
void put_step(ojson& doc, const StepData& s) {
  doc["x_hat"] = vector_json(s.x_hat);
  doc["L"] = matrix_json(s.L);
  doc["M"] = matrix_json(s.M);
  doc["t"] = vector_json(s.t);
  doc["xstar"] = columns_json(s.xstar);
  if (s.has_ustar) doc["ustar"] = columns_json(s.ustar);
}

// Like dump(2), but an array of scalars (a vector or a matrix row) stays on one line; dump(2) would
// put each of the thousands of numbers of a problem on its own line.
void write_pretty(const ojson& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    bool first = true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!first) out += ",\n";
      first = false;
      out += pad + ojson(it.key()).dump() + ": ";
      write_pretty(it.value(), indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (v.is_array() && !v.empty() && std::any_of(v.begin(), v.end(), [](const ojson& e) { return e.is_structured(); })) {
    out += "[\n";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) out += ",\n";
      out += pad;
      write_pretty(v[i], indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += v.dump(-1, ' ', false, ojson::error_handler_t::replace);
  }
}

std::string pretty(const ojson& v) {
  std::string out;
  write_pretty(v, 0, out);
  out += '\n';
  return out;
}

}  // namespace

Problem problem_from_json(const std::string& text) {
  const std::string root = "problem";
  try {
    const json doc = parse_text(text, root);
    if (!doc.is_object()) fail(root + ": expected a JSON object, got " + doc.type_name());
    const json& format = require(doc, "format", root);
    if (!format.is_string() || format.get<std::string>() != "lbmpc-problem")
      fail(root + ".format: expected \"lbmpc-problem\", got " + format.dump());
    const json& version = require(doc, "version", root);
    if (!version.is_number()) fail(root + ".version: expected an integer, got " + version.type_name());
    if (!(version.is_number_integer() && version.get<std::int64_t>() == 1))
      fail(root + ".version: unsupported version " + version.dump() + " (this reader knows version 1)");

    Problem p;
    Dimensions& d = p.dims;
    d.n = read_dimension(doc, "n", root);
    d.m = read_dimension(doc, "m", root);
    d.N = read_dimension(doc, "N", root);
    const int n = d.n, m = d.m, N = d.N;
    p.A = read_matrix(require(doc, "A", root), root + ".A", n, n);
    p.B = read_matrix(require(doc, "B", root), root + ".B", n, m);
    p.s = read_vector(require(doc, "s", root), root + ".s", n);
    p.K = read_matrix(require(doc, "K", root), root + ".K", m, n);
    p.Qt = read_matrix(require(doc, "Qt", root), root + ".Qt", n, n);
    p.Qtf = read_matrix(require(doc, "Qtf", root), root + ".Qtf", n, n);
    p.R = read_matrix(require(doc, "R", root), root + ".R", m, m);

    const json& stages = require(doc, "stages", root);
    require_array(stages, root + ".stages", "an array of stages");
    if (stages.size() == 1) {
      const StageConstraints st = read_stage(stages[0], root + ".stages[0]", n, m);
      const std::int64_t per_stage = st.Fx.size() + st.fx.size() + st.Fu.size() + st.fu.size() + 3 * st.soft_x.size();
      if (per_stage * N > kMaxExpandedEntries)
        fail(root + ".stages: expanding the single stage to N = " + std::to_string(N) + " stages needs " +
             std::to_string(per_stage * N) + " numbers, more than the limit " + std::to_string(kMaxExpandedEntries));
      p.stages.assign(static_cast<std::size_t>(N), st);
    } else if (static_cast<std::int64_t>(stages.size()) == N) {
      p.stages.reserve(static_cast<std::size_t>(N));
      for (int i = 0; i < N; ++i)
        p.stages.push_back(read_stage(stages[static_cast<std::size_t>(i)], index_path(root + ".stages", static_cast<std::size_t>(i)), n, m));
    } else {
      fail(root + ".stages: expected 1 entry (used for every stage) or N = " + std::to_string(N) + " entries, got " +
           std::to_string(stages.size()));
    }
    for (const auto& st : p.stages) {
      d.lx.push_back(static_cast<int>(st.Fx.rows()));
      d.lu.push_back(static_cast<int>(st.Fu.rows()));
    }

    const std::string tpath = root + ".terminal";
    const json& term = require(doc, "terminal", root);
    require_object(term, tpath);
    p.terminal.F_xTheta = read_matrix(require(term, "F_xTheta", tpath), tpath + ".F_xTheta", -1, n);
    d.lt = static_cast<int>(p.terminal.F_xTheta.rows());
    p.terminal.F_theta = read_matrix(require(term, "F_theta", tpath), tpath + ".F_theta", d.lt, m);
    p.terminal.f_xTheta = read_vector(require(term, "f_xTheta", tpath), tpath + ".f_xTheta", d.lt);
    d.j = static_cast<int>(read_integer(require(term, "j", tpath), tpath + ".j", 1, N));
    if (const json* soft = optional(term, "soft"))
      p.terminal.soft = read_soft(*soft, tpath + ".soft", d.lt, &p.terminal.F_xTheta);

    // Problem::validate names fields without the "problem." root; add it so every message from
    // this reader reads the same way.
    if (const Error e = p.validate(); !e.ok())
      fail(e.message.rfind(root, 0) == 0 ? e.message : root + "." + e.message);
    return p;
  } catch (const json::exception& e) {
    // Only reachable through a bug above (a get<> on an unchecked type); still one line, not a crash.
    fail(root + ": " + strip_nlohmann_prefix(e.what()));
  }
}

std::string problem_to_json(const Problem& p, const std::string& metadata_json) {
  ojson doc;
  doc["format"] = "lbmpc-problem";
  doc["version"] = 1;
  doc["n"] = p.dims.n;
  doc["m"] = p.dims.m;
  doc["N"] = p.dims.N;
  doc["A"] = matrix_json(p.A);
  doc["B"] = matrix_json(p.B);
  doc["s"] = vector_json(p.s);
  doc["K"] = matrix_json(p.K);
  doc["Qt"] = matrix_json(p.Qt);
  doc["Qtf"] = matrix_json(p.Qtf);
  doc["R"] = matrix_json(p.R);
  ojson stages = ojson::array();
  for (const auto& st : p.stages) {
    ojson s;
    s["Fx"] = matrix_json(st.Fx);
    s["fx"] = vector_json(st.fx);
    s["Fu"] = matrix_json(st.Fu);
    s["fu"] = vector_json(st.fu);
    if (!st.soft_x.empty()) s["soft_x"] = soft_json(st.soft_x);
    stages.push_back(std::move(s));
  }
  doc["stages"] = std::move(stages);
  ojson term;
  term["F_xTheta"] = matrix_json(p.terminal.F_xTheta);
  term["F_theta"] = matrix_json(p.terminal.F_theta);
  term["f_xTheta"] = vector_json(p.terminal.f_xTheta);
  term["j"] = p.dims.j;
  if (!p.terminal.soft.empty()) term["soft"] = soft_json(p.terminal.soft);
  doc["terminal"] = std::move(term);
  if (!metadata_json.empty()) {
    ojson meta = ojson::parse(metadata_json, nullptr, false);
    if (!meta.is_object()) fail("metadata: expected a JSON object");
    doc["metadata"] = std::move(meta);
  }
  return pretty(doc);
}

StepData step_from_json(const std::string& text, const Dimensions& dims) {
  const std::string root = "step";
  check_step_dimensions(dims, root);
  try {
    return step_from_document(parse_text(text, root), dims, root);
  } catch (const json::exception& e) {
    fail(root + ": " + strip_nlohmann_prefix(e.what()));
  }
}

std::string step_to_json(const StepData& s) {
  ojson doc;
  put_step(doc, s);
  return pretty(doc);
}

std::string step_record_to_json(const StepData& s, int k) {
  ojson doc;
  doc["k"] = k;
  put_step(doc, s);
  return doc.dump();  // one line; nlohmann prints the shortest digits that read back to the same double
}

std::string solution_to_json(const Solution& sol, const SolveInfo& info) {
  ojson doc;
  doc["status"] = std::string(to_string(info.status));
  doc["iterations"] = info.iterations;
  // A solution that was never filled (failed setup) has no columns; u0() would read past the end.
  doc["u0"] = sol.u.cols() > 0 ? vector_json(sol.u.col(0)) : ojson::array();
  doc["c"] = columns_json(sol.c);
  doc["theta"] = vector_json(sol.theta);
  doc["objective"] = number(sol.objective);
  doc["solve_time_us"] = number(info.solve_time_us);
  doc["primal_residual"] = number(info.primal_residual);
  doc["dual_residual"] = number(info.dual_residual);
  doc["xt"] = columns_json(sol.xt);
  doc["xb"] = columns_json(sol.xb);
  if (sol.multipliers.size() > 0) doc["multipliers"] = vector_json(sol.multipliers);
  if (sol.slack.size() > 0) {  // a problem with soft rows: what the answer gave up
    doc["softened"] = info.softened;
    doc["max_slack"] = number(info.max_slack);
    doc["slack"] = vector_json(sol.slack);
  }
  return pretty(doc);
}

std::string read_text_file(const std::string& path) {
  std::ifstream in = open_input(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path + ": read error");
  return text;
}

Problem read_problem_file(const std::string& path) {
  const std::string text = read_text_file(path);
  try {
    return problem_from_json(text);
  } catch (const InputError& e) {
    fail(path + ": " + e.what());
  }
}

StepData read_step_file(const std::string& path, const Dimensions& dims) {
  const std::string text = read_text_file(path);
  try {
    return step_from_json(text, dims);
  } catch (const InputError& e) {
    fail(path + ": " + e.what());
  }
}

std::vector<StepData> read_step_records(const std::string& path, const Dimensions& dims, std::vector<int>* k) {
  check_step_dimensions(dims, path);
  std::ifstream in = open_input(path);
  std::vector<StepData> steps;
  if (k) k->clear();
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    if (blank(line)) continue;
    try {
      int index = 0;
      steps.push_back(step_record_from_line(line, dims, static_cast<int>(steps.size()), index));
      if (k) k->push_back(index);
    } catch (const InputError& e) {
      fail(path + ": line " + std::to_string(number) + ": " + e.what());
    } catch (const json::exception& e) {
      fail(path + ": line " + std::to_string(number) + ": step: " + strip_nlohmann_prefix(e.what()));
    }
  }
  if (in.bad()) fail(path + ": read error");
  if (steps.empty()) fail(path + ": no step records (the file is empty)");
  return steps;
}

int recorded_horizon(const std::string& path) {
  std::ifstream in = open_input(path);
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    if (blank(line)) continue;
    const std::string where = path + ": line " + std::to_string(number) + ": ";
    std::size_t N = 0;
    try {
      N = record_horizon(parse_text(line, "step", false), "step");
    } catch (const InputError& e) {
      fail(where + e.what());
    }
    if (N == 0) fail(where + "step.xstar: one vector for every stage does not tell the horizon N");
    if (N > static_cast<std::size_t>(kMaxDimension))
      fail(where + "step.xstar: " + std::to_string(N) + " vectors exceed the limit " + std::to_string(kMaxDimension));
    return static_cast<int>(N);
  }
  if (in.bad()) fail(path + ": read error");
  fail(path + ": no step records (the file is empty)");
}

}  // namespace lbmpc
