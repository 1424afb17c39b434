#pragma once
// Checks of the errors that reach the user (common/error.h).
#include <gtest/gtest.h>

#include <exception>
#include <string>

#include "common/error.h"

namespace stokes::test {

// The message of the InputError that f() throws; "" and a test failure when it throws
// something else or nothing.
template <class F>
std::string input_error_message(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing was thrown";
  return "";
}

}  // namespace stokes::test

// The message `haystack` mentions `needle`.
#define EXPECT_CONTAINS(haystack, needle)                           \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "message '" << (haystack) << "' does not mention '" << (needle) << "'"
