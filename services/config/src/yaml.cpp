#include "edgeflight/config/yaml.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

namespace edgeflight::config {

YAML::Node parse_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root && !root.IsNull() && !root.IsMap()) {
    throw ConfigError(origin + ": top level must be a mapping of keys to values");
  }
  return root;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config file '" + path + "' cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
template <typename T>
std::string shortest(T value) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  std::string s(buf, r.ptr);
  // "1" would read back as the same number, but "1.0" shows that the key takes a fraction.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
}  // namespace

std::string number_text(double value) { return shortest(value); }
std::string number_text(float value) { return shortest(value); }

YamlLoader::YamlLoader(const YAML::Node& root, std::string origin) : origin_(std::move(origin)) {
  levels_.push_back(Level{root, {}});
}

YAML::Node YamlLoader::child(const char* name) {
  Level& level = levels_.back();
  level.declared.insert(name);
  if (!level.node || !level.node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = level.node;  // const: looking up never inserts
  return map[name];
}

void YamlLoader::enter(const char* name) {
  const YAML::Node n = child(name);
  if (n && !n.IsNull() && !n.IsMap()) fail(path_.path(name), "expected a mapping of keys, got " + describe(n));
  path_.push(name);
  levels_.push_back(Level{n, {}});
}

void YamlLoader::leave() {
  collect_unknown(levels_.back());
  levels_.pop_back();
  path_.pop();
}

void YamlLoader::collect_unknown(const Level& level) {
  if (!level.node || !level.node.IsMap()) return;
  for (const auto& kv : level.node) {
    const std::string key = kv.first.as<std::string>();
    if (level.declared.count(key) == 0) unknown_.push_back(path_.path(key));
  }
}

void YamlLoader::reject_unknown() {
  collect_unknown(levels_.front());
  if (unknown_.empty()) return;
  std::sort(unknown_.begin(), unknown_.end());
  std::string list;
  for (const auto& k : unknown_) list += (list.empty() ? "" : ", ") + k;
  throw ConfigError(origin_ + ": unknown key(s): " + list);
}

void YamlLoader::fail(const std::string& key, const std::string& why) const {
  throw ConfigError(origin_ + ": " + key + ": " + why);
}

std::string YamlLoader::describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

std::string YamlPrinter::value_text(const std::string& v) {
  std::string s = "\"";
  for (char c : v) {
    if (c == '"' || c == '\\') s += '\\';
    s += c;
  }
  return s + "\"";
}

void YamlPrinter::line(const char* name, const std::string& value, const Param& p, const std::string& allowed) {
  std::string comment = p.doc;
  std::string detail;
  if (*p.unit != '\0') detail += std::string("[") + p.unit + "]";
  const std::string range = allowed.empty() ? range_text(p) : allowed;
  if (!range.empty()) detail += (detail.empty() ? "" : " ") + std::string(allowed.empty() ? "range " : "one of ") + range;
  if (!detail.empty()) comment += (comment.empty() ? "" : "  ") + detail;
  out_ += std::string(static_cast<std::size_t>(indent_), ' ') + name + ": " + value;
  if (!comment.empty()) out_ += "  # " + comment;
  out_ += "\n";
}

void YamlPrinter::open(const char* name) {
  out_ += std::string(static_cast<std::size_t>(indent_), ' ') + name + ":\n";
  indent_ += 2;
}

}  // namespace edgeflight::config
