#pragma once
// EF_REQUIRE_DATASET(take): skips the current GoogleTest test when the recorded dataset (or the
// given take folder of it) is absent, with one line saying how to get it.
//
// Tests that need the dataset carry "RealData" in their suite or test name: ef_test(... DATASET)
// runs them as their own ctest entry (NAME_realdata) that ctest reports as skipped when the data
// is missing, while the rest of the binary still counts as passed. A test that asks for the
// dataset without that name would hide its skip inside a passing entry, so it fails instead.
#include <gtest/gtest.h>

#include <string>

#include "edgeflight/testsupport/dataset.hpp"

#define EF_REQUIRE_DATASET(take)                                                                       \
  do {                                                                                               \
    const ::testing::TestInfo* ef_info_ = ::testing::UnitTest::GetInstance()->current_test_info();  \
    ASSERT_NE((std::string(ef_info_->test_suite_name()) + ef_info_->name()).find("RealData"),       \
              std::string::npos)                                                                     \
        << "a test that needs the dataset must have RealData in its name (require_dataset.hpp)";    \
    const std::string ef_missing_ = ::edgeflight::testsupport::dataset_missing(take);                \
    if (!ef_missing_.empty()) GTEST_SKIP() << ef_missing_;                                           \
  } while (0)
