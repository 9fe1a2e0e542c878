#include "edgeflight/offline/config_file.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

#include "edgeflight/runtime/config.hpp"

namespace edgeflight::offline {

namespace {
// An enum-valued key given by name; the error lists the allowed names ("a|b").
template <typename E>
void get_choice(runtime::YamlOverrides& y, const std::string& key, const char* label,
                std::initializer_list<std::pair<const char*, E>> choices, E& value) {
  std::string text;
  y.get(key, text);
  if (text.empty()) return;
  std::string allowed;
  for (const auto& [name, v] : choices) {
    if (text == name) {
      value = v;
      return;
    }
    allowed += (allowed.empty() ? "" : "|") + std::string(name);
  }
  throw std::invalid_argument(y.origin() + ": " + label + ": '" + text + "' is not " + allowed);
}
}  // namespace

void apply_config_overrides(runtime::YamlOverrides& y, const std::string& prefix, edgeflow::Config& c) {
  const auto k = [&prefix](const char* key) { return prefix + key; };
  y.get(k("max_width"), c.max_width);
  y.get(k("max_height"), c.max_height);
  y.get(k("half_window"), c.half_window);
  y.get(k("search"), c.search);
  y.get(k("subpixel"), c.subpixel);
  get_choice(y, k("subpixel_method"), "subpixel_method",
             {{"parabola", edgeflow::SubpixelMethod::kParabola}, {"equiangular", edgeflow::SubpixelMethod::kEquiangular}},
             c.subpixel_method);
  get_choice(y, k("gradient"), "gradient",
             {{"central_difference", edgeflow::GradientKind::kCentralDifference}, {"sobel", edgeflow::GradientKind::kSobel}},
             c.gradient);
  y.get(k("horizon_max"), c.horizon_max);
  y.get(k("adaptive_horizon"), c.adaptive_horizon);
  y.get(k("cross_axis_fraction"), c.cross_axis_fraction);
  y.get(k("baseline_m"), c.baseline_m);
  y.get(k("fov_x_rad"), c.fov_x_rad);
  y.get(k("fov_y_rad"), c.fov_y_rad);
  y.get(k("stereo"), c.stereo);
  y.get(k("disparity_min_px"), c.disparity_min_px);
  y.get(k("disparity_max_px"), c.disparity_max_px);
  y.get(k("disparity_offset_px"), c.disparity_offset_px);
  y.get(k("min_disparity_px"), c.min_disparity_px);
  y.get(k("texture_ref"), c.texture_ref);
  y.get(k("residual_ref_px"), c.residual_ref_px);
}

namespace {

void apply(runtime::YamlOverrides& y, const std::string& prefix, edgeflow::Config& c) {
  apply_config_overrides(y, prefix, c);
  y.reject_unknown();
  c.validate();
}

}  // namespace

void apply_config_text(const std::string& text, const std::string& origin, edgeflow::Config& config) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(origin + ": invalid YAML: " + e.what());
  }
  const bool nested = root.IsMap() && root["edgeflow"] && root["edgeflow"].IsMap();
  runtime::YamlOverrides y = runtime::YamlOverrides::from_string(text, origin);
  edgeflow::Config c = config;
  apply(y, nested ? "edgeflow." : "", c);
  config = c;
}

void apply_config_file(const std::string& path, edgeflow::Config& config) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open config file");
  std::stringstream ss;
  ss << f.rdbuf();
  apply_config_text(ss.str(), path, config);
}

}  // namespace edgeflight::offline
