#include "shell/fault_spec.hpp"

#include <cmath>
#include <sstream>

#include "shell/parse.hpp"

namespace shell {

bool FaultSpec::parse(const std::string& text, FaultSpec& out, std::string& error) {
  out = FaultSpec{};
  out.text_ = text;
  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    const auto comma = text.find(',', b);
    parts.push_back(text.substr(b, comma == std::string::npos ? std::string::npos : comma - b));
    if (comma == std::string::npos) break;
    b = comma + 1;
  }
  out.kind_ = parts.front();
  if (out.kind_.empty() || out.kind_.find('=') != std::string::npos) return out.fail("expected KIND[,KEY=VALUE]...", error);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const auto eq = part.find('=');
    if (eq == std::string::npos || eq == 0) return out.fail("expected KEY=VALUE, got '" + part + "'", error);
    const std::string key = part.substr(0, eq);
    if (out.has(key.c_str())) return out.fail("key '" + key + "' given twice", error);
    out.keys_.emplace_back(key, part.substr(eq + 1));
  }
  out.used_.assign(out.keys_.size(), false);
  return true;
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

bool FaultSpec::number(const char* key, double lo, double hi, double def, double& out, std::string& error) {
  const std::string* v = find(key);
  if (v == nullptr) {
    out = def;
    return true;
  }
  double x = 0.0;
  if (!parse_number(*v, x) || x < lo || x > hi) {
    std::ostringstream s;
    s << "'" << key << "' must be a number in [" << lo << ", " << hi << "], got '" << *v << "'";
    return fail(s.str(), error);
  }
  out = x;
  return true;
}

bool FaultSpec::integer(const char* key, long long lo, long long hi, long long def, long long& out, std::string& error) {
  const std::string* v = find(key);
  if (v == nullptr) {
    out = def;
    return true;
  }
  long long x = 0;
  if (!parse_integer(*v, x) || x < lo || x > hi) {
    std::ostringstream s;
    s << "'" << key << "' must be a whole number in [" << lo << ", " << hi << "], got '" << *v << "'";
    return fail(s.str(), error);
  }
  out = x;
  return true;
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
