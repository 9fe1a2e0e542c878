#include "edgeflight/testsupport/dataset.hpp"

#include <cstdlib>
#include <system_error>

namespace edgeflight::testsupport {

namespace fs = std::filesystem;

fs::path dataset_dir() {
  const char* dir = std::getenv("EF_DATASET_DIR");
  if (dir != nullptr && *dir != '\0') return fs::path(dir);
  const char* src = std::getenv("EF_SOURCE_DIR");
  const fs::path root = src != nullptr && *src != '\0' ? fs::path(src) : fs::path(EF_DEFAULT_SOURCE_DIR);
  return (root / ".." / "shared" / "datasets" / "stereoboard_downward").lexically_normal();
}

std::string dataset_missing(const std::string& take) {
  const fs::path dir = take.empty() ? dataset_dir() : dataset_dir() / take;
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return {};
  return std::string(kDatasetMissing) + " (" + dir.string() +
         "): run ./edgeflight fetch-data, or set EF_DATASET_DIR to the folder holding take1, take3, take4";
}

}  // namespace edgeflight::testsupport
