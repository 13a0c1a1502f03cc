// iiwa-rt-hist FILE: reads a histogram in cyclictest's -h format (cyclictest's own output or
// iiwa-rt-probe --histogram) with rt/cyclictest_format and prints one JSON object: count,
// overflows, min/avg/max and the nearest-rank percentiles p50/p99/p999/p9999 in us. Used by
// compare_cyclictest.sh so both tools' results are reduced by the same code.
// Exit codes: 0 ok, 2 bad options or unreadable / malformed file.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rt/cyclictest_format.hpp"

int main(int argc, char** argv) {
  std::string path;
  std::size_t thread = 0;
  CLI::App app{"iiwa-rt-hist: summarise a cyclictest-format histogram as JSON"};
  app.add_option("file", path, "histogram file")->required();
  app.add_option("--thread", thread, "thread column (default 0)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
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
  const rt::CyclictestHistogram& h = threads[thread];
  const nlohmann::json j = {{"file", path},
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
