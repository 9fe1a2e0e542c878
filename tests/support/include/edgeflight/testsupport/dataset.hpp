#pragma once
// Where the tests and benchmarks find the recorded stereo-board dataset (takes 1, 3 and 4).
// One lookup for all of them, so that a clone without the dataset beside it skips those tests
// with the same hint everywhere instead of failing on a missing file.
#include <filesystem>
#include <string>

namespace edgeflight::testsupport {

// $EF_DATASET_DIR if set, else ../shared/datasets/stereoboard_downward beside the repository root
// ($EF_SOURCE_DIR, set by ctest, else the source tree this library was configured from).
std::filesystem::path dataset_dir();

// Empty if dataset_dir()/take (or dataset_dir() itself for take == "") exists; otherwise one line
// that names the missing folder and says how to get it. Starts with kDatasetMissing.
std::string dataset_missing(const std::string& take = "");

// Every "dataset missing" message starts with this; ctest marks tests whose output holds it as
// skipped (cmake/EdgeFlight.cmake), so keep the two in step.
inline constexpr const char* kDatasetMissing = "recorded dataset not found";

}  // namespace edgeflight::testsupport
