#include "edgeflight/offline/config_file.hpp"

#include "edgeflight/config/yaml.hpp"

namespace edgeflight::offline {

namespace {
// The keys under `edgeflow:` (the form edgeflow_service's files use too).
struct Nested {
  edgeflow::Config& edgeflow;
  template <class V>
  void visit(V& v) {
    v.section("edgeflow", edgeflow);
  }
};
}  // namespace

void apply_config_text(const std::string& text, const std::string& origin, edgeflow::Config& config) {
  const YAML::Node root = config::parse_yaml(text, origin);
  const bool nested = root.IsMap() && root["edgeflow"] && root["edgeflow"].IsMap();
  edgeflow::Config c = config;
  config::YamlLoader loader(root, origin);
  if (nested) {
    Nested n{c};
    n.visit(loader);
  } else {
    c.visit(loader);
  }
  loader.reject_unknown();
  config::validate(c, nested ? "edgeflow" : "");
  config = c;
}

void apply_config_file(const std::string& path, edgeflow::Config& config) {
  apply_config_text(config::read_file(path), path, config);
}

std::string config_yaml(const edgeflow::Config& config) {
  edgeflow::Config c = config;
  return config::to_yaml(Nested{c});
}

}  // namespace edgeflight::offline
