#include "edgeflight/runtime/config.hpp"

#include <fstream>

namespace edgeflight::runtime {

YamlOverrides YamlOverrides::from_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config file '" + path + "' cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_string(ss.str(), path);
}

YamlOverrides YamlOverrides::from_string(const std::string& text, const std::string& origin) {
  YamlOverrides y;
  y.origin_ = origin;
  try {
    y.root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                      ": " + e.msg);
  }
  if (y.root_ && !y.root_.IsNull() && !y.root_.IsMap()) {
    throw ConfigError(origin + ": top level must be a mapping of keys to values");
  }
  return y;
}

YAML::Node YamlOverrides::find(const std::string& dotted) const {
  if (empty()) return YAML::Node(YAML::NodeType::Undefined);
  // yaml-cpp nodes are handles: walking must copy via reset(), never assign, or it would
  // overwrite the tree it walks.
  YAML::Node cur;
  cur.reset(root_);
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string part = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!cur.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node next = cur[part];
    if (!next) return YAML::Node(YAML::NodeType::Undefined);
    cur.reset(next);
    if (dot == std::string::npos) return cur;
    start = dot + 1;
  }
}

std::string YamlOverrides::scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "<a list>";
  if (n.IsMap()) return "<a mapping>";
  return "<null>";
}

void YamlOverrides::collect_leaves(const YAML::Node& n, const std::string& prefix,
                                   std::set<std::string>& out) const {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const auto key = kv.first.as<std::string>();
      const auto full = prefix.empty() ? key : prefix + "." + key;
      if (used_.count(full)) continue;
      collect_leaves(kv.second, full, out);
    }
  } else {
    out.insert(prefix);
  }
}

void YamlOverrides::reject_unknown() const {
  if (empty()) return;
  std::set<std::string> unknown;
  collect_leaves(root_, "", unknown);
  if (unknown.empty()) return;
  std::string list;
  for (const auto& k : unknown) list += (list.empty() ? "" : ", ") + k;
  throw ConfigError(origin_ + ": unknown key(s): " + list);
}

}  // namespace edgeflight::runtime
