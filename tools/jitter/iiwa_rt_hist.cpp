// iiwa-rt-hist FILE [FILE...]: reads histograms in cyclictest's -h format (cyclictest's own output,
// iiwa-rt-probe or iiwa-mpc --histogram) with rt/cyclictest_format and prints one JSON object for
// their sum (bins added, min/max over all, average weighted by the counts): count, overflows,
// min/avg/max and the nearest-rank percentiles p50/p99/p999/p9999 in us. Used by
// compare_cyclictest.sh so both tools' results are reduced by the same code; several files are the
// rounds of one measurement.
// Exit codes: 0 ok, 2 bad options or unreadable / malformed file.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rt/cyclictest_format.hpp"
#include "shell/options.hpp"

namespace {

// The sum of the rounds: bins added, min/max over all, the average weighted by the counts.
struct Sum {
  rt::CyclictestHistogram h;
  double avg_sum = 0.0;
  bool empty = true;
};

// Adds one file's thread column; false + error for an unreadable or mismatching file.
bool add_file(const std::string& path, std::size_t thread, const std::string& first_path, Sum& s, std::string& error) {
  std::vector<rt::CyclictestHistogram> threads;
  if (!rt::read_cyclictest_file(path, threads, error)) return false;
  if (thread >= threads.size()) return error = path + " has " + std::to_string(threads.size()) + " thread column(s)", false;
  const rt::CyclictestHistogram& t = threads[thread];
  s.avg_sum += static_cast<double>(t.avg_us) * static_cast<double>(t.count());
  if (s.empty) {
    s.h = t;
    s.empty = false;
    return true;
  }
  if (t.bins.size() != s.h.bins.size())
    return error = path + " has " + std::to_string(t.bins.size()) + " bins, " + first_path + " " +
                   std::to_string(s.h.bins.size()),
           false;
  for (std::size_t i = 0; i < s.h.bins.size(); ++i) s.h.bins[i] += t.bins[i];
  s.h.total += t.total;
  s.h.min_us = std::min(s.h.min_us, t.min_us);
  s.h.max_us = std::max(s.h.max_us, t.max_us);
  s.h.overflows += t.overflows;
  s.h.overflow_others += t.overflow_others + t.overflow_cycles.size();
  return true;
}

nlohmann::json summary(const std::vector<std::string>& paths, const rt::CyclictestHistogram& h) {
  const std::string path = paths.size() == 1 ? paths[0] : paths[0] + " (+" + std::to_string(paths.size() - 1) + " rounds)";
  return {{"file", path},         {"files", paths.size()},         {"bins", h.bins.size()},
          {"count", h.count()},   {"overflows", h.overflows},      {"min", h.min_us},
          {"avg", h.avg_us},      {"max", h.max_us},               {"p50", h.percentile_us(0.50)},
          {"p99", h.percentile_us(0.99)}, {"p999", h.percentile_us(0.999)}, {"p9999", h.percentile_us(0.9999)}};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::size_t thread = 0;
  CLI::App app{"iiwa-rt-hist: summarise cyclictest-format histograms (summed) as JSON"};
  app.add_option("files", paths, "histogram file(s)")->required();
  app.add_option("--thread", thread, "thread column (default 0)");
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  Sum s;
  std::string error;
  for (const std::string& path : paths)
    if (!add_file(path, thread, paths[0], s, error)) {
      std::cerr << "iiwa-rt-hist: " << error << "\n";
      return shell::code(shell::ExitCode::BadUsage);
    }
  if (s.h.count() > 0) s.h.avg_us = static_cast<std::uint64_t>(s.avg_sum / static_cast<double>(s.h.count()));
  std::cout << summary(paths, s.h).dump() << "\n";
  return shell::code(shell::ExitCode::Ok);
}
