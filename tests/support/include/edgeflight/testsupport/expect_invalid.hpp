#pragma once
// Shared by the tests: a configuration error must be std::invalid_argument naming the key.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

template <typename Fn>
void expect_invalid_naming(Fn&& fn, const std::string& expected) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one naming " << expected;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}
