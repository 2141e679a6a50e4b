// The firmware header of a problem (embedded_header.hpp). The output must stay byte for byte that
// of scripts/export_header.py: same order of arrays, same names, Python's float repr for numbers
// (tests/cli/test_cli_export.py compares the two on the quadrotor, the mass chain and a soft
// problem). Change both or neither.
#include "lbmpc/embedded_header.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cctype>
#include <string>
#include <vector>

#include "lbmpc/error.hpp"

namespace lbmpc {
namespace {

// Python's repr(float(x)): the shortest digits that read back as x, in fixed notation when the
// decimal exponent e is in -4 <= e < 16 (always with a fractional part: "1.0"), else scientific
// with at least two exponent digits ("1e-05", "1.5e+16").
std::string python_repr(double x) {
  char text[64];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, x, std::chars_format::scientific);
  (void)ec;  // 64 characters hold any double
  const std::string sci(text, end);
  const std::size_t e_at = sci.find('e');
  std::string mantissa = sci.substr(0, e_at);
  const int exponent = std::stoi(sci.substr(e_at + 1));
  std::string sign;
  if (mantissa[0] == '-') {
    sign = "-";
    mantissa.erase(0, 1);
  }
  std::string digits = mantissa;
  digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
  if (exponent < -4 || exponent >= 16) {
    std::string out = sign + digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    const int magnitude = exponent < 0 ? -exponent : exponent;
    out += std::string("e") + (exponent < 0 ? "-" : "+") + (magnitude < 10 ? "0" : "") + std::to_string(magnitude);
    return out;
  }
  if (exponent < 0) return sign + "0." + std::string(static_cast<std::size_t>(-exponent - 1), '0') + digits;
  const auto integer_digits = static_cast<std::size_t>(exponent + 1);
  if (digits.size() <= integer_digits) return sign + digits + std::string(integer_digits - digits.size(), '0') + ".0";
  return sign + digits.substr(0, integer_digits) + "." + digits.substr(integer_digits);
}

using Values = std::vector<double>;

Values column_major(const Eigen::MatrixXd& matrix) { return Values(matrix.data(), matrix.data() + matrix.size()); }
Values values_of(const Eigen::VectorXd& vector) { return Values(vector.data(), vector.data() + vector.size()); }

// The array definitions, in the order they are made (the script's Writer).
class Writer {
 public:
  explicit Writer(HeaderScalar scalar) : float_(scalar == HeaderScalar::Float) {}

  // Defines `name` (nothing for no values, which the views take as nullptr) and returns how a view
  // refers to it.
  std::string array(const std::string& name, const Values& values) {
    if (values.empty()) return "nullptr";
    std::string body;
    for (std::size_t i = 0; i < values.size(); ++i) body += (i ? ", " : "") + literal(values[i]);
    lines_.push_back("inline constexpr " + scalar() + " " + name + "[" + std::to_string(values.size()) + "] = {" +
                     body + "};");
    return name;
  }
  std::string int_array(const std::string& name, const std::vector<int>& values) {
    std::string body;
    for (std::size_t i = 0; i < values.size(); ++i) body += (i ? ", " : "") + std::to_string(values[i]);
    lines_.push_back("inline constexpr int " + name + "[" + std::to_string(values.size()) + "] = {" + body + "};");
    return name;
  }
  // A SoftView initialiser ({} for none) over new arrays prefix_rows, prefix_l1, prefix_l2.
  std::string soft(const std::string& prefix, const SoftRows& soft) {
    if (soft.empty()) return "{}";
    const std::string rows = int_array(prefix + "_rows", soft.rows);
    const std::string l1 = array(prefix + "_l1", values_of(soft.l1));
    const std::string l2 = array(prefix + "_l2", values_of(soft.l2));
    return "{" + std::to_string(soft.size()) + ", " + rows + ", " + l1 + ", " + l2 + "}";
  }
  [[nodiscard]] std::string scalar() const { return float_ ? "float" : "double"; }
  std::vector<std::string>& lines() { return lines_; }

 private:
  [[nodiscard]] std::string literal(double x) const { return python_repr(x) + (float_ ? "f" : ""); }

  bool float_;
  std::vector<std::string> lines_;
};

bool is_identifier_path(const std::string& name) {
  if (name.empty()) return false;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = name.find("::", start);
    const std::string part = name.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (part.empty() || std::isdigit(static_cast<unsigned char>(part[0]))) return false;
    for (char c : part)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    if (end == std::string::npos) return true;
    start = end + 2;
  }
}

// What makes two stages the same arrays in the header (the script's key: the four arrays and the
// soft rows, compared by value).
struct StageKey {
  Values Fx, fx, Fu, fu;
  std::vector<int> soft_rows;
  Values soft_l1, soft_l2;
  bool operator==(const StageKey&) const = default;
};

}  // namespace

FixedSizes fixed_sizes(const Problem& problem) {
  FixedSizes sizes;
  for (int lx : problem.dims.lx) sizes.max_lx = std::max(sizes.max_lx, lx);
  for (int lu : problem.dims.lu) sizes.max_lu = std::max(sizes.max_lu, lu);
  sizes.soft_rows = problem.soft_row_count();
  return sizes;
}

std::string problem_to_header(const Problem& p, const HeaderOptions& options) {
  if (!is_identifier_path(options.name_space))
    throw InputError("namespace: not a C++ identifier: '" + options.name_space + "'");
  const Dimensions& d = p.dims;
  Writer w(options.scalar);
  std::vector<std::string> out;
  const std::size_t slash = options.source.find_last_of('/');
  const std::string file = slash == std::string::npos ? options.source : options.source.substr(slash + 1);
  out.push_back("// Generated by lbmpc export (or scripts/export_header.py) from " + file + ": do not edit.");
  out.push_back("#pragma once");
  out.push_back("#include \"lbmpc/embedded/views.hpp\"");
  out.push_back("");
  out.push_back("namespace " + options.name_space + " {");
  out.push_back("");
  out.push_back("inline constexpr int n = " + std::to_string(d.n) + ", m = " + std::to_string(d.m) +
                ", N = " + std::to_string(d.N) + ", j = " + std::to_string(d.j) + ", lt = " + std::to_string(d.lt) +
                ";");
  const FixedSizes sizes = fixed_sizes(p);
  out.push_back("inline constexpr int max_lx = " + std::to_string(sizes.max_lx) + ", max_lu = " +
                std::to_string(sizes.max_lu) + ", soft_rows = " + std::to_string(sizes.soft_rows) + ";");

  const std::string A = w.array("A", column_major(p.A)), B = w.array("B", column_major(p.B)),
                    K = w.array("K", column_major(p.K)), Qt = w.array("Qt", column_major(p.Qt)),
                    Qtf = w.array("Qtf", column_major(p.Qtf)), R = w.array("R", column_major(p.R)),
                    s = w.array("s", values_of(p.s)),
                    F_xTheta = w.array("F_xTheta", column_major(p.terminal.F_xTheta)),
                    F_theta = w.array("F_theta", column_major(p.terminal.F_theta)),
                    f_xTheta = w.array("f_xTheta", values_of(p.terminal.f_xTheta));

  std::vector<StageKey> written;
  std::vector<std::vector<std::string>> names;  // of each written stage's arrays and SoftView
  std::string stage_entries;
  for (int i = 0; i < d.N; ++i) {
    const StageConstraints& st = p.stages[static_cast<std::size_t>(i)];
    StageKey key{column_major(st.Fx), values_of(st.fx),      column_major(st.Fu),
                 values_of(st.fu),    st.soft_x.rows,        values_of(st.soft_x.l1),
                 values_of(st.soft_x.l2)};
    auto found = std::find(written.begin(), written.end(), key);
    if (found == written.end()) {
      const std::string k = "stage" + std::to_string(written.size());
      names.push_back({w.array(k + "_Fx", key.Fx), w.array(k + "_fx", key.fx), w.array(k + "_Fu", key.Fu),
                       w.array(k + "_fu", key.fu), w.soft(k + "_soft", st.soft_x)});
      written.push_back(std::move(key));
      found = written.end() - 1;
    }
    const std::vector<std::string>& n = names[static_cast<std::size_t>(found - written.begin())];
    stage_entries += std::string(i ? ", " : "") + "{" + std::to_string(st.fx.size()) + ", " +
                     std::to_string(st.fu.size()) + ", " + n[0] + ", " + n[1] + ", " + n[2] + ", " + n[3] + ", " +
                     n[4] + "}";
  }
  const std::string terminal_soft = w.soft("terminal_soft", p.terminal.soft);

  const std::string S = w.scalar();
  out.insert(out.end(), w.lines().begin(), w.lines().end());
  out.push_back("inline constexpr lbmpc::embedded::StageView<" + S + "> stages[N] = {" + stage_entries + "};");
  out.push_back("inline constexpr lbmpc::embedded::ProblemView<" + S + "> problem = {n, m, N, j, lt, " + A + ", " +
                B + ", " + s + ", " + K + ", " + Qt + ", " + Qtf + ", " + R + ", stages, " + F_xTheta + ", " +
                F_theta + ", " + f_xTheta + ", " + terminal_soft + "};");
  out.push_back("");
  out.push_back("}  // namespace " + options.name_space);
  out.push_back("");
  std::string text;
  for (std::size_t i = 0; i < out.size(); ++i) text += (i ? "\n" : "") + out[i];
  return text;
}

std::string header_namespace_for(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  name = name.substr(0, name.find('.'));
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) c = '_';
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "_" + name;
  return name;
}

}  // namespace lbmpc
