// Text output for the emitters: indentation, number literals, atomic file writes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace codegen {

class CodeWriter {
 public:
  // Appends one line at the current indentation.
  CodeWriter& line(const std::string& s = "");
  CodeWriter& open(const std::string& s);   // line + '{' and indent
  CodeWriter& close(const std::string& s = "}");
  const std::string& str() const { return out_; }

 private:
  std::string out_;
  int indent_ = 0;
};

// Shortest round-trip literal of a double, always a valid C++ double literal ("0.2025", "1.0", "-4.371139000186238e-08").
std::string lit(double x);
std::string idx(int i);

// "c0 * a + c1 * b + ..." skipping exact zeros and folding +-1; "0.0" if everything vanishes.
// terms: (coefficient, expression) pairs.
std::string linear_combination(const std::vector<std::pair<double, std::string>>& terms);

// Writes `content` to `path` through a temporary file and a rename: never a partial file.
// Leaves an existing identical file untouched (keeps its timestamp).
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace codegen
