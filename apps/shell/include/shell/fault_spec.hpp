// The one grammar of the fault specs every program takes (iiwa-mpc-bringup --inject-fault,
// iiwa-drive-sim --fault, iiwa-fault-proxy --fault):
//
//   KIND[,KEY=VALUE]...        e.g.  nan,start=2,dur=0.05   silent,node=3,start=1   loss,p=0.05,dir=r2c
//
// A kind and named values, no key twice. Common keys: start (s) and dur (s) of the fault's window; what
// each kind takes is its program's (the help of --fault). FaultSpec::parse() checks the grammar; the
// program then reads the kind's keys (number(), integer(), choice()) and calls finish(), which refuses
// a key the kind does not take. Every error names the spec, the key and what is expected.
#pragma once

#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace shell {

class FaultSpec {
 public:
  // false + error for a spec that is not KIND[,KEY=VALUE]...
  static bool parse(const std::string& text, FaultSpec& out, std::string& error);
  // The same, and the kind's index in `kinds` (a program's table of its kinds' names).
  static bool parse(const std::string& text, std::span<const char* const> kinds, FaultSpec& out, int& kind,
                    std::string& error);

  const std::string& text() const noexcept { return text_; }
  const std::string& kind() const noexcept { return kind_; }
  // The kind's index in `kinds` (a program's table of its kinds' names); false + error naming them all.
  bool kind_index(std::span<const char* const> kinds, int& index, std::string& error) const;
  bool has(const char* key) const noexcept;

  // The key's value in [lo, hi], or `def` when the spec does not have it.
  bool number(const char* key, double lo, double hi, double def, double& out, std::string& error);
  // The same, for a whole number; required: the spec must have it.
  bool integer(const char* key, long long lo, long long hi, long long def, long long& out, std::string& error);
  bool required_number(const char* key, double lo, double hi, double& out, std::string& error);
  bool required_integer(const char* key, long long lo, long long hi, long long& out, std::string& error);
  // One of `allowed`, or `def`.
  bool choice(const char* key, std::initializer_list<const char*> allowed, const char* def, std::string& out,
              std::string& error);
  // Every key was read by the kind; false + error naming the first one it does not take.
  bool finish(std::string& error) const;

 private:
  const std::string* find(const char* key);
  bool fail(const std::string& what, std::string& error) const;
  template <class T, class Parse>
  bool value(const char* key, T lo, T hi, T def, T& out, const char* what, Parse parse, std::string& error);

  std::string text_, kind_;
  std::vector<std::pair<std::string, std::string>> keys_;
  std::vector<bool> used_;
};

}  // namespace shell
