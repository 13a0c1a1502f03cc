#include "shell/fault_spec.hpp"

#include <cmath>
#include <sstream>

#include "shell/parse.hpp"

namespace shell {

bool FaultSpec::parse(const std::string& text, FaultSpec& out, std::string& error) {
  out = FaultSpec{};
  out.text_ = text;
  std::stringstream ss(text);
  std::getline(ss, out.kind_, ',');
  if (out.kind_.empty() || out.kind_.find('=') != std::string::npos) return out.fail("expected KIND[,KEY=VALUE]...", error);
  if (text.back() == ',') return out.fail("expected KEY=VALUE after the last ','", error);
  for (std::string part; std::getline(ss, part, ',');) {
    const auto eq = part.find('=');
    if (eq == std::string::npos || eq == 0) return out.fail("expected KEY=VALUE, got '" + part + "'", error);
    const std::string key = part.substr(0, eq);
    if (out.has(key.c_str())) return out.fail("key '" + key + "' given twice", error);
    out.keys_.emplace_back(key, part.substr(eq + 1));
  }
  out.used_.assign(out.keys_.size(), false);
  return true;
}

bool FaultSpec::parse(const std::string& text, std::span<const char* const> kinds, FaultSpec& out, int& kind,
                      std::string& error) {
  return parse(text, out, error) && out.kind_index(kinds, kind, error);
}

bool FaultSpec::kind_index(std::span<const char* const> kinds, int& index, std::string& error) const {
  std::ostringstream list;
  int i = 0;
  for (const char* k : kinds) {
    if (kind_ == k) {
      index = i;
      return true;
    }
    list << (i++ == 0 ? "" : ", ") << k;
  }
  return fail("the kind must be one of " + list.str() + ", not '" + kind_ + "'", error);
}

bool FaultSpec::fail(const std::string& what, std::string& error) const {
  error = "fault '" + text_ + "': " + what;
  return false;
}

bool FaultSpec::has(const char* key) const noexcept {
  for (const auto& kv : keys_)
    if (kv.first == key) return true;
  return false;
}

const std::string* FaultSpec::find(const char* key) {
  for (std::size_t i = 0; i < keys_.size(); ++i)
    if (keys_[i].first == key) {
      used_[i] = true;
      return &keys_[i].second;
    }
  return nullptr;
}

template <class T, class Parse>
bool FaultSpec::value(const char* key, T lo, T hi, T def, T& out, const char* what, Parse parse, std::string& error) {
  const std::string* v = find(key);
  if (v == nullptr) {
    out = def;
    return true;
  }
  T x{};
  if (!parse(*v, x) || x < lo || x > hi) {
    std::ostringstream s;
    s << "'" << key << "' must be " << what << " in [" << lo << ", " << hi << "], got '" << *v << "'";
    return fail(s.str(), error);
  }
  out = x;
  return true;
}

bool FaultSpec::number(const char* key, double lo, double hi, double def, double& out, std::string& error) {
  return value(key, lo, hi, def, out, "a number", [](const std::string& t, double& x) { return parse_number(t, x); }, error);
}

bool FaultSpec::integer(const char* key, long long lo, long long hi, long long def, long long& out, std::string& error) {
  return value(key, lo, hi, def, out, "a whole number", [](const std::string& t, long long& x) { return parse_integer(t, x); },
               error);
}

bool FaultSpec::required_number(const char* key, double lo, double hi, double& out, std::string& error) {
  if (!has(key)) return fail(kind_ + " needs " + key + "=...", error);
  return number(key, lo, hi, 0.0, out, error);
}

bool FaultSpec::required_integer(const char* key, long long lo, long long hi, long long& out, std::string& error) {
  if (!has(key)) return fail(kind_ + " needs " + key + "=...", error);
  return integer(key, lo, hi, 0, out, error);
}

bool FaultSpec::choice(const char* key, std::initializer_list<const char*> allowed, const char* def, std::string& out,
                       std::string& error) {
  const std::string* v = find(key);
  if (v == nullptr) {
    out = def;
    return true;
  }
  std::ostringstream s;
  s << "'" << key << "' must be one of ";
  const char* sep = "";
  for (const char* a : allowed) {
    if (*v == a) {
      out = *v;
      return true;
    }
    s << sep << a;
    sep = ", ";
  }
  s << ", got '" << *v << "'";
  return fail(s.str(), error);
}

bool FaultSpec::finish(std::string& error) const {
  for (std::size_t i = 0; i < keys_.size(); ++i)
    if (!used_[i]) return fail(kind_ + " takes no key '" + keys_[i].first + "'", error);
  return true;
}

}  // namespace shell
