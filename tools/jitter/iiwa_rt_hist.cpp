// iiwa-rt-hist FILE [FILE...]: reads histograms in cyclictest's -h format (cyclictest's own output,
// iiwa-rt-probe or iiwa-mpc --histogram) with rt/cyclictest_format and prints one JSON object for
// their sum (bins added, min/max over all, average weighted by the counts): count, overflows,
// min/avg/max and the nearest-rank percentiles p50/p99/p999/p9999 in us. Used by
// compare_cyclictest.sh so both tools' results are reduced by the same code; several files are the
// rounds of one measurement.
// Exit codes: 0 ok, 2 bad options or unreadable / malformed file.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rt/cyclictest_format.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> paths;
  std::size_t thread = 0;
  CLI::App app{"iiwa-rt-hist: summarise cyclictest-format histograms (summed) as JSON"};
  app.add_option("files", paths, "histogram file(s)")->required();
  app.add_option("--thread", thread, "thread column (default 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  rt::CyclictestHistogram h;
  double avg_sum = 0.0;
  bool first = true;
  for (const std::string& path : paths) {
    std::vector<rt::CyclictestHistogram> threads;
    std::string error;
    if (!rt::read_cyclictest_file(path, threads, error)) {
      std::cerr << "iiwa-rt-hist: " << error << "\n";
      return 2;
    }
    if (thread >= threads.size()) {
      std::cerr << "iiwa-rt-hist: " << path << " has " << threads.size() << " thread column(s)\n";
      return 2;
    }
    const rt::CyclictestHistogram& t = threads[thread];
    if (first) {
      h = t;
      avg_sum = static_cast<double>(t.avg_us) * static_cast<double>(t.count());
      first = false;
      continue;
    }
    if (t.bins.size() != h.bins.size()) {
      std::cerr << "iiwa-rt-hist: " << path << " has " << t.bins.size() << " bins, " << paths[0] << " " << h.bins.size() << "\n";
      return 2;
    }
    for (std::size_t i = 0; i < h.bins.size(); ++i) h.bins[i] += t.bins[i];
    h.total += t.total;
    h.min_us = std::min(h.min_us, t.min_us);
    h.max_us = std::max(h.max_us, t.max_us);
    h.overflows += t.overflows;
    h.overflow_others += t.overflow_others + t.overflow_cycles.size();
    avg_sum += static_cast<double>(t.avg_us) * static_cast<double>(t.count());
  }
  if (h.count() > 0) h.avg_us = static_cast<std::uint64_t>(avg_sum / static_cast<double>(h.count()));
  const std::string path = paths.size() == 1 ? paths[0] : paths[0] + " (+" + std::to_string(paths.size() - 1) + " rounds)";
  const nlohmann::json j = {{"file", path},
                            {"files", paths.size()},
                            {"bins", h.bins.size()},
                            {"count", h.count()},
                            {"overflows", h.overflows},
                            {"min", h.min_us},
                            {"avg", h.avg_us},
                            {"max", h.max_us},
                            {"p50", h.percentile_us(0.50)},
                            {"p99", h.percentile_us(0.99)},
                            {"p999", h.percentile_us(0.999)},
                            {"p9999", h.percentile_us(0.9999)}};
  std::cout << j.dump() << "\n";
  return 0;
}
