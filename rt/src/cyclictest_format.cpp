// Writer and parser of cyclictest's histogram format (see cyclictest_format.hpp).
#include "rt/cyclictest_format.hpp"

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "rt/clock.hpp"

namespace rt {
namespace {

std::uint64_t us_floor(std::int64_t ns) { return ns > 0 ? static_cast<std::uint64_t>(ns / kNsPerUs) : 0; }

void appendf(std::string& out, const char* fmt, std::uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, fmt, v);
  out += buf;
}

// Splits on spaces and tabs.
std::vector<std::string_view> fields(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

bool to_u64(std::string_view s, std::uint64_t& v) {
  if (s.empty()) return false;
  v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return true;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }

// "# Key: v0 v1 ..." -> one value per thread; false if malformed.
bool per_thread_values(std::string_view rest, std::vector<std::uint64_t>& values) {
  values.clear();
  for (std::string_view f : fields(rest)) {
    std::uint64_t v;
    if (!to_u64(f, v)) return false;
    values.push_back(v);
  }
  return !values.empty();
}

// "# Thread N: c0 c1 ... [# K others]": the overflow cycles of thread N (ignored if there is no
// thread N); the error, or nullptr.
const char* parse_thread_line(std::string_view line, std::vector<CyclictestHistogram>& threads) {
  const std::size_t colon = line.find(':');
  std::uint64_t t;
  if (colon == std::string_view::npos || !to_u64(line.substr(9, colon - 9), t)) return "malformed '# Thread N:' line";
  if (t >= threads.size()) return nullptr;
  std::string_view rest = line.substr(colon + 1);
  const std::size_t hash = rest.find('#');
  if (hash != std::string_view::npos) {
    const auto extra = fields(rest.substr(hash + 1));
    if (extra.size() != 2 || extra[1] != "others" || !to_u64(extra[0], threads[t].overflow_others))
      return "malformed '# N others' in a thread line";
    rest = rest.substr(0, hash);
  }
  for (std::string_view f : fields(rest)) {
    std::uint64_t c;
    if (!to_u64(f, c)) return "malformed cycle number in a thread line";
    threads[t].overflow_cycles.push_back(c);
  }
  return nullptr;
}

// "bin count0 count1 ...": the next bin of every thread (the first such line sets the thread
// count); the error, or nullptr.
const char* parse_bins_line(std::string_view line, std::vector<CyclictestHistogram>& threads) {
  const auto f = fields(line);
  std::uint64_t bin;
  if (f.size() < 2 || !to_u64(f[0], bin)) return "malformed histogram line";
  const std::size_t cols = f.size() - 1;
  if (threads.empty()) threads.resize(cols);
  if (cols != threads.size()) return "histogram line with a different number of columns";
  if (bin != threads[0].bins.size()) return "histogram bins are not consecutive from 0";
  for (std::size_t t = 0; t < cols; ++t) {
    std::uint64_t c;
    if (!to_u64(f[t + 1], c)) return "malformed count in a histogram line";
    threads[t].bins.push_back(c);
  }
  return nullptr;
}

}  // namespace

double CyclictestHistogram::percentile_us(double q) const noexcept {
  if (count() == 0) return 0.0;
  if (q >= 1.0) return static_cast<double>(max_us);
  return histogram_percentile_us(bins, overflows, static_cast<double>(max_us), q);
}

CyclictestHistogram to_cyclictest(const LatencyHistogram& h) {
  CyclictestHistogram c;
  c.bins.assign(h.bins().begin(), h.bins().end());
  c.total = h.in_range();
  c.min_us = us_floor(h.min_ns());
  c.max_us = us_floor(h.max_ns());
  c.avg_us = h.count() ? us_floor(static_cast<std::int64_t>(h.avg_ns())) : 0;
  c.overflows = h.overflows();
  c.overflow_cycles.assign(h.outliers().begin(), h.outliers().end());
  c.overflow_others = h.outliers_dropped();
  return c;
}

std::string format_cyclictest(const CyclictestHistogram& h) {
  std::string out = "# Histogram\n";
  out.reserve(h.bins.size() * 14 + 256);
  for (std::size_t i = 0; i < h.bins.size(); ++i) {
    appendf(out, "%06" PRIu64 " ", i);
    appendf(out, "%06" PRIu64 "\n", h.bins[i]);
  }
  appendf(out, "# Total: %09" PRIu64 "\n", h.total);
  appendf(out, "# Min Latencies: %05" PRIu64 "\n", h.min_us);
  appendf(out, "# Avg Latencies: %05" PRIu64 "\n", h.avg_us);
  appendf(out, "# Max Latencies: %05" PRIu64 "\n", h.max_us);
  appendf(out, "# Histogram Overflows: %05" PRIu64 "\n", h.overflows);
  out += "# Histogram Overflow at cycle number:\n# Thread 0:";
  for (std::uint64_t c : h.overflow_cycles) appendf(out, " %05" PRIu64, c);
  if (h.overflow_others > 0) appendf(out, " # %05" PRIu64 " others", h.overflow_others);
  out += "\n\n";
  return out;
}

bool parse_cyclictest(std::string_view text, std::vector<CyclictestHistogram>& threads, std::string& error) {
  threads.clear();
  bool in_hist = false;
  bool seen_hist = false;
  std::size_t line_no = 0;
  std::vector<std::uint64_t> values;
  auto fail = [&](const std::string& msg) {
    error = "line " + std::to_string(line_no) + ": " + msg;
    threads.clear();
    return false;
  };
  auto set_all = [&](std::string_view rest, std::uint64_t CyclictestHistogram::*field, const char* key) {
    if (!per_thread_values(rest, values)) return fail(std::string("malformed '") + key + "' line");
    for (std::size_t t = 0; t < values.size() && t < threads.size(); ++t) threads[t].*field = values[t];
    return true;
  };

  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty() || line == "\r") {
      if (pos > text.size()) break;
      continue;
    }
    if (starts_with(line, "# Histogram Overflows:")) {
      if (!set_all(line.substr(22), &CyclictestHistogram::overflows, "Histogram Overflows")) return false;
    } else if (starts_with(line, "# Histogram Overflow at cycle number:")) {
      in_hist = false;
    } else if (starts_with(line, "# Histogram")) {
      in_hist = seen_hist = true;
    } else if (starts_with(line, "# Total:")) {
      in_hist = false;
      if (!set_all(line.substr(8), &CyclictestHistogram::total, "Total")) return false;
    } else if (starts_with(line, "# Min Latencies:")) {
      if (!set_all(line.substr(16), &CyclictestHistogram::min_us, "Min Latencies")) return false;
    } else if (starts_with(line, "# Avg Latencies:")) {
      if (!set_all(line.substr(16), &CyclictestHistogram::avg_us, "Avg Latencies")) return false;
    } else if (starts_with(line, "# Max Latencies:")) {
      if (!set_all(line.substr(16), &CyclictestHistogram::max_us, "Max Latencies")) return false;
    } else if (starts_with(line, "# Thread ")) {
      if (const char* e = parse_thread_line(line, threads)) return fail(e);
    } else if (in_hist && line[0] >= '0' && line[0] <= '9') {
      if (const char* e = parse_bins_line(line, threads)) return fail(e);
    }
    // anything else: ignored
  }
  if (!seen_hist) {
    error = "no '# Histogram' section (was cyclictest run with -h N?)";
    return false;
  }
  if (threads.empty()) {
    error = "the histogram has no bins";
    return false;
  }
  return true;
}

bool read_cyclictest_file(const std::string& path, std::vector<CyclictestHistogram>& threads, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!parse_cyclictest(ss.str(), threads, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

bool write_cyclictest_file(const std::string& path, const CyclictestHistogram& h, std::string& error) {
  std::ofstream out(path);
  out << format_cyclictest(h);
  out.close();
  if (!out) {
    error = "cannot write " + path;
    return false;
  }
  return true;
}

}  // namespace rt
