#include "edgeflight/edgeflow/board_file.hpp"

#include <string_view>

#include "edgeflight/config/yaml.hpp"

namespace edgeflight::edgeflow {
namespace {

// The keys of Config that a board calibration measures; the file carries only these.
constexpr std::string_view kBoardKeys[] = {"disparity_offset_px"};

bool is_board_key(const char* name) {
  for (std::string_view k : kBoardKeys) {
    if (k == name) return true;
  }
  return false;
}

// Passes only the board keys of Config's visit() on to `v` (their declaration stays in one place).
template <class V>
struct BoardKeysVisitor {
  V& v;
  template <typename T>
  void operator()(const char* name, T& field, const config::Param& p = {}) {
    if (is_board_key(name)) v(name, field, p);
  }
  template <typename E>
  void choice(const char*, E&, std::initializer_list<config::Choice<std::type_identity_t<E>>>, const config::Param& = {}) {}
  template <typename S>
  void section(const char*, S&) {}
  template <typename F>
  void group(const char*, F&&) {}
  template <typename T>
  void check(const char*, const T&, bool, const char*) {}
};

struct BoardKeys {
  Config& config;
  template <class V>
  void visit(V& v) {
    BoardKeysVisitor<V> only{v};
    config.visit(only);
  }
};

// The file's layout: `board:` metadata, then `edgeflow:` (a whole Config when loading, the board
// keys only when writing).
template <class Edgeflow>
struct File {
  BoardInfo& board;
  Edgeflow& edgeflow;
  template <class V>
  void visit(V& v) {
    v.section("board", board);
    v.section("edgeflow", edgeflow);
  }
};

}  // namespace

BoardInfo apply_board_text(const std::string& yaml_text, const std::string& origin, Config& config) {
  const YAML::Node root = config::parse_yaml(yaml_text, origin);
  if (!root.IsMap() || !root["board"]) {
    throw config::ConfigError(origin + ": not a board file (no `board:` section; efctl calibrate stereo writes one)");
  }
  BoardInfo board;
  Config c = config;
  File<Config> file{board, c};
  config::YamlLoader loader(root, origin);
  file.visit(loader);
  loader.reject_unknown();
  try {
    config::validate(file);
  } catch (const config::ConfigError& e) {
    throw config::ConfigError(origin + ": " + e.what());
  }
  // A board file without the offset would leave whatever was in force and still be taken for a
  // calibration.
  if (!root["edgeflow"] || !root["edgeflow"].IsMap() || !root["edgeflow"]["disparity_offset_px"]) {
    throw config::ConfigError(origin + ": no edgeflow.disparity_offset_px (a board file carries the calibrated offset)");
  }
  config = c;
  return board;
}

BoardInfo apply_board_file(const std::string& path, Config& config) {
  return apply_board_text(config::read_file(path), path, config);
}

std::string board_file_yaml(const BoardInfo& board, const Config& config) {
  Config c = config;
  BoardInfo b = board;
  BoardKeys keys{c};
  return config::to_yaml(File<BoardKeys>{b, keys});
}

}  // namespace edgeflight::edgeflow
