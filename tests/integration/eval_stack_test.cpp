// `efctl eval --stack` as a user runs it: efctl starts hw_bridge dataset, edgeflow_service,
// controller_service and efctl record as real processes over DDS (domains 5-7), and the live
// controller's velocity must score like the offline "EdgeFlow filtered" row of the same run.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "edgeflight/testsupport/process.hpp"
#include "edgeflight/testsupport/require_dataset.hpp"

namespace ts = edgeflight::testsupport;
namespace fs = std::filesystem;

namespace {

std::string real_take() { return (ts::dataset_dir() / "take3").string(); }

// The number after "key":{... "field": in the JSON line efctl eval --json prints (NaN if absent).
double json_field(const std::string& json, const std::string& key, const std::string& field) {
  const auto k = json.find("\"" + key + "\":{");
  if (k == std::string::npos) return NAN;
  const auto f = json.find("\"" + field + "\":", k);
  if (f == std::string::npos) return NAN;
  return std::strtod(json.c_str() + f + field.size() + 3, nullptr);
}

// A folder of the project's programs with `name` swapped for `script` (absent when empty).
std::string bin_dir_with(const std::string& name, const std::string& script) {
  const fs::path dir = fs::temp_directory_path() / ("eval_stack_test_bin_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* b : {"efctl", "hw_bridge", "edgeflow_service", "controller_service"}) {
    if (b == name) continue;
    fs::create_symlink(ts::bin(b), dir / b);
  }
  if (!script.empty()) {
    const std::string p = (dir / name).string();
    FILE* f = std::fopen(p.c_str(), "w");
    std::fputs(script.c_str(), f);
    std::fclose(f);
    ::chmod(p.c_str(), 0755);
  }
  return dir.string();
}

// efctl eval --stack on take3 with the programs of `bin_dir`; returns the exit status.
int eval_stack_with(const std::string& bin_dir, std::string& err) {
  std::string out;
  return ts::run({ts::bin("efctl"), "eval", real_take(), "--no-lk", "--stack", "--domain",
                  std::to_string(ts::unique_domain(5))},
                 120, &out, &err, {{"EF_BIN_DIR", bin_dir}});
}

}  // namespace

TEST(EvalStackRealData, LiveControllerAgreesWithOfflineFilteredRow) {
  EF_REQUIRE_DATASET("take3");
  const int dom = ts::unique_domain(5);
  std::string out, err;
  const int rc = ts::run({ts::bin("efctl"), "eval", real_take(), "--no-lk", "--json", "--stack", "--domain", std::to_string(dom)},
                         400, &out, &err);
  ASSERT_EQ(rc, 0) << err;
  const double off_x = json_field(out, "edgeflow_filtered", "mse_x"), off_y = json_field(out, "edgeflow_filtered", "mse_y");
  const double live_x = json_field(out, "stack", "mse_x"), live_y = json_field(out, "stack", "mse_y");
  std::printf("take3 MSE x offline %.6f live %.6f, y offline %.6f live %.6f\n", off_x, live_x, off_y, live_y);
  ASSERT_TRUE(std::isfinite(live_x) && std::isfinite(live_y)) << out;
  ASSERT_GT(off_x, 0.0);
  ASSERT_GT(off_y, 0.0);
  EXPECT_LE(std::abs(live_x - off_x), 0.01 * off_x);
  EXPECT_LE(std::abs(live_y - off_y), 0.01 * off_y);

  // The table prints the row beside the offline one.
  ASSERT_EQ(ts::run({ts::bin("efctl"), "eval", real_take(), "--no-lk", "--stack", "--domain", std::to_string(dom)}, 400, &out,
                    &err),
            0)
      << err;
  EXPECT_NE(out.find("stack (controller, live DDS)"), std::string::npos) << out;
  EXPECT_NE(out.find("stack vs EdgeFlow filtered MSE x"), std::string::npos) << out;
}

TEST(EvalStackRealData, MissingProgramIsAClearError) {
  EF_REQUIRE_DATASET("take3");
  const std::string dir = bin_dir_with("hw_bridge", "");
  std::string err;
  const int rc = eval_stack_with(dir, err);
  EXPECT_EQ(rc, 1) << err;
  EXPECT_NE(err.find("hw_bridge not found in " + dir), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(EvalStackRealData, FailingChildIsAClearErrorAndStopsTheOthers) {
  EF_REQUIRE_DATASET("take3");
  const std::string dir = bin_dir_with("edgeflow_service", "#!/bin/sh\necho 'edgeflow_service: broken on purpose' >&2\nexit 3\n");
  std::string err;
  const int rc = eval_stack_with(dir, err);
  EXPECT_EQ(rc, 1) << err;
  EXPECT_NE(err.find("edgeflow_service exited with 3: edgeflow_service: broken on purpose"), std::string::npos) << err;
  // Nothing the run started is left: no process runs from the replaced folder.
  // ("[/]": the pattern does not match the shell running pgrep.)
  const std::string ps = "pgrep -f '[/]" + dir.substr(1) + "' >/dev/null";
  EXPECT_NE(std::system(ps.c_str()), 0) << "a child of efctl eval --stack outlived it";
  fs::remove_all(dir);
}
