#pragma once
// Running ef_offline_cli (the same add_commands efctl uses) from a command-level test: exit code,
// stdout and stderr of one run, in a per-process scratch folder.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace edgeflight::offline::test {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// A folder of this test process under the system's temp directory, created on first use.
inline std::filesystem::path work_dir() {
  static const std::filesystem::path d = [] {
    std::filesystem::path p = std::filesystem::temp_directory_path() / ("ef_offline_cli_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return d;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// `$EF_BIN_DIR/ef_offline_cli ARGS` through the shell.
inline CliRun run(const std::string& args) {
  const char* bin = std::getenv("EF_BIN_DIR");
  const std::string exe = std::string(bin != nullptr ? bin : ".") + "/ef_offline_cli";
  const std::filesystem::path o = work_dir() / "stdout.txt", e = work_dir() / "stderr.txt";
  const std::string cmd = exe + " " + args + " >" + o.string() + " 2>" + e.string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

}  // namespace edgeflight::offline::test
