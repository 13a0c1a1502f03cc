#include "code_writer.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "error.hpp"

namespace codegen {

CodeWriter& CodeWriter::line(const std::string& s) {
  if (!s.empty()) out_.append(static_cast<size_t>(2 * indent_), ' ');
  out_ += s;
  out_ += '\n';
  return *this;
}

CodeWriter& CodeWriter::open(const std::string& s) {
  line(s.empty() ? "{" : s + " {");
  ++indent_;
  return *this;
}

CodeWriter& CodeWriter::close(const std::string& s) {
  --indent_;
  return line(s);
}

std::string lit(double x) {
  if (std::isnan(x)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(x)) return x > 0 ? "std::numeric_limits<double>::infinity()" : "-std::numeric_limits<double>::infinity()";
  if (x == 0.0) return "0.0";  // also folds -0.0
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string idx(int i) { return std::to_string(i); }

std::string linear_combination(const std::vector<std::pair<double, std::string>>& terms) {
  std::string out;
  for (const auto& [c, e] : terms) {
    if (c == 0.0) continue;
    std::string t;
    bool negative = c < 0.0;
    const double a = std::fabs(c);
    t = (a == 1.0) ? e : lit(a) + " * " + e;
    if (out.empty()) {
      out = negative ? "-" + t : t;
    } else {
      out += negative ? " - " + t : " + " + t;
    }
  }
  return out.empty() ? "0.0" : out;
}

void write_file_atomically(const std::string& path, const std::string& content) {
  {
    std::ifstream old(path, std::ios::binary);
    if (old) {
      std::stringstream ss;
      ss << old.rdbuf();
      if (ss.str() == content) return;
    }
  }
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  if (ec) throw Error(path + ": cannot create the output folder: " + ec.message());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(tmp + ": cannot open for writing: " + std::strerror(errno));
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw Error(tmp + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(path + ": cannot rename the temporary file into place: " + why);
  }
}

}  // namespace codegen
