#pragma once
// The message of the InputError thrown by a callable; fails the test if none (or another
// exception) is thrown.
#include <gtest/gtest.h>

#include <string>

#include "lbmpc/error.hpp"

namespace lbmpc::test {

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return {};
}

}  // namespace lbmpc::test
