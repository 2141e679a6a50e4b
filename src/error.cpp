#include "lbmpc/error.hpp"

namespace lbmpc {

namespace {
std::string printable_one_line(const std::string& s) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}
}  // namespace

InputError::InputError(const std::string& message) : std::runtime_error(printable_one_line(message)) {}

void throw_if_error(const Error& error) {
  if (!error.ok()) throw InputError(error.message);
}

}  // namespace lbmpc
