// Strict reading of a YAML configuration document, shared by every reader of the task file (the
// controller's sections in control/task_config.cpp, the simulated robot's in apps/shell/).
//
//   ConfigDocument doc(text, "robot/tasks/x.yaml", {"ocp.horizon=60"});  // parses, applies overrides
//   Section top = doc.top();              // the top-level mapping
//   Section ocp = top.child("ocp");       // a required section; top.has("sim") for optional ones
//   int n = ocp.integer("horizon", 1, 128);
//   ocp.finish();                         // every key of the section was read, else "unknown key"
//   top.finish();                         // after every reader had `top`: no unknown top-level key
//
// Every error throws ConfigError with the file and the dotted key: "x.yaml: key 'ocp.horizon': must
// be an integer in [1, 128], got -3". An override of a key the document does not have is an error
// too. Not for the real-time path.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace task {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A mapping being read: remembers its dotted path for messages and which keys were used.
class Section {
 public:
  Section(const YAML::Node& node, std::string path, std::string source);

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return static_cast<bool>(node_[k]); }
  // True if k is the scalar `text` (a keyword such as "preset" in place of a value).
  bool is_word(const std::string& k, const std::string& text) const {
    const YAML::Node n = node_[k];
    return n && n.IsScalar() && n.Scalar() == text;
  }

  double number(const std::string& k, double lo, double hi);
  double number_or(const std::string& k, double lo, double hi, double def);
  long integer(const std::string& k, long lo, long hi);
  long integer_or(const std::string& k, long lo, long hi, long def);
  std::string choice(const std::string& k, const std::set<std::string>& allowed, const std::string& def);
  // A list of names (strings).
  std::vector<std::string> words(const std::string& k);
  // A list of exactly `size` finite numbers in [lo, hi].
  Eigen::VectorXd vector(const std::string& k, int size, double lo, double hi);
  template <int Size>
  Eigen::Matrix<double, Size, 1> vector(const std::string& k, double lo, double hi) {
    return vector(k, Size, lo, hi);
  }
  Section child(const std::string& k);
  // Marks k as read without reading it (a section another reader owns).
  void skip(const std::string& k) { used_.insert(k); }
  // Unknown keys are errors (a typo must not silently keep a default).
  void finish() const;

 private:
  YAML::Node get(const std::string& k);
  double checked_number(const YAML::Node& n, const std::string& full_key, double lo, double hi) const;

  YAML::Node node_;
  std::string path_;
  std::string source_;
  std::set<std::string> used_;
};

class ConfigDocument {
 public:
  // Parses `text` (named `source` in messages) and applies the "dotted.key=value" overrides.
  ConfigDocument(const std::string& text, const std::string& source, const std::vector<std::string>& overrides = {});
  static ConfigDocument from_file(const std::string& path, const std::vector<std::string>& overrides = {});

  const std::string& source() const noexcept { return source_; }
  Section top() const { return Section(root_, "", source_); }

 private:
  YAML::Node root_;
  std::string source_;
};

}  // namespace task
