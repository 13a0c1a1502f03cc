#include "task/config_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace task {

Section::Section(const YAML::Node& node, std::string path, std::string source)
    : node_(node), path_(std::move(path)), source_(std::move(source)) {
  if (!node_.IsMap()) fail(path_.empty() ? "the file" : path_, "must be a mapping");
}

void Section::fail(const std::string& key, const std::string& what) const {
  throw ConfigError(source_ + ": key '" + key + "': " + what);
}

YAML::Node Section::get(const std::string& k) {
  used_.insert(k);
  const YAML::Node n = node_[k];
  if (!n) fail(key(k), "missing");
  return n;
}

double Section::checked_number(const YAML::Node& n, const std::string& full_key, double lo, double hi) const {
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(full_key, "must be a number");
  if (!std::isfinite(v)) fail(full_key, "must be finite, got " + n.Scalar());
  if (v < lo || v > hi) {
    std::ostringstream s;
    s << "must be in [" << lo << ", " << hi << "], got " << v;
    fail(full_key, s.str());
  }
  return v;
}

double Section::number(const std::string& k, double lo, double hi) { return checked_number(get(k), key(k), lo, hi); }

double Section::number_or(const std::string& k, double lo, double hi, double def) {
  if (has(k)) return number(k, lo, hi);
  used_.insert(k);
  return def;
}

long Section::integer(const std::string& k, long lo, long hi) {
  const YAML::Node n = get(k);
  long v = 0;
  if (!n.IsScalar() || !YAML::convert<long>::decode(n, v)) fail(key(k), "must be an integer");
  if (v < lo || v > hi)
    fail(key(k), "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  return v;
}

long Section::integer_or(const std::string& k, long lo, long hi, long def) {
  if (has(k)) return integer(k, lo, hi);
  used_.insert(k);
  return def;
}

std::string Section::choice(const std::string& k, const std::set<std::string>& allowed, const std::string& def) {
  if (!has(k)) {
    used_.insert(k);
    return def;
  }
  const YAML::Node n = get(k);
  if (!n.IsScalar() || !allowed.count(n.Scalar())) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(key(k), "must be one of " + list);
  }
  return n.Scalar();
}

std::vector<std::string> Section::words(const std::string& k) {
  const YAML::Node n = get(k);
  if (!n.IsSequence()) fail(key(k), "must be a list of names");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) fail(key(k) + "[" + std::to_string(i) + "]", "must be a name");
    out.push_back(n[i].Scalar());
  }
  return out;
}

Eigen::VectorXd Section::vector(const std::string& k, int size, double lo, double hi) {
  const YAML::Node n = get(k);
  if (!n.IsSequence() || n.size() != static_cast<std::size_t>(size))
    fail(key(k), "must be a list of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i)
    v(i) = checked_number(n[static_cast<std::size_t>(i)], key(k) + "[" + std::to_string(i) + "]", lo, hi);
  return v;
}

Section Section::child(const std::string& k) { return Section(get(k), key(k), source_); }

void Section::finish() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!used_.count(k)) fail(key(k), "unknown key");
  }
}

namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    const auto dot = path.find('.', b);
    parts.push_back(path.substr(b, dot == std::string::npos ? std::string::npos : dot - b));
    if (dot == std::string::npos) break;
    b = dot + 1;
  }
  return parts;
}

void apply_override(YAML::Node root, const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(source + ": override '" + assignment + "': expected key=value");
  const std::string path = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception&) {
    throw ConfigError(source + ": override '" + assignment + "': value is not valid YAML");
  }
  const std::vector<std::string> parts = split_path(path);
  // Walk with a node stack: yaml-cpp's assignment rebinds, so keep every level alive.
  std::vector<YAML::Node> nodes{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = nodes.back()[parts[i]];
    if (!next || !next.IsMap())
      throw ConfigError(source + ": override '" + assignment + "': no section '" + parts[i] + "'");
    nodes.push_back(next);
  }
  if (!nodes.back()[parts.back()])
    throw ConfigError(source + ": override '" + assignment + "': no key '" + path + "' in the file");
  nodes.back()[parts.back()] = value;
}

}  // namespace

ConfigDocument::ConfigDocument(const std::string& text, const std::string& source,
                               const std::vector<std::string>& overrides)
    : source_(source) {
  try {
    root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  if (!root_ || root_.IsNull()) throw ConfigError(source + ": empty file");
  if (!root_.IsMap()) throw ConfigError(source + ": the file must be a mapping");
  for (const std::string& o : overrides) apply_override(root_, o, source);
}

ConfigDocument ConfigDocument::from_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ConfigDocument(ss.str(), path, overrides);
}

}  // namespace task
