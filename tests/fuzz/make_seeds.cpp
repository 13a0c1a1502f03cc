// Writes the seed corpora of the FRI fuzz targets (tests/fuzz/corpus/fri_*), so that they are
// reproducible: valid monitoring and command datagrams of every version, with IO values, plus a few
// edge cases. Run by hand after a layout change: build/bin/fuzz_make_seeds tests/fuzz/corpus
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "../fri/fixtures.hpp"

namespace fs = std::filesystem;

namespace {
void write(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds CORPUS_DIR\n";
    return 2;
  }
  const fs::path root(argv[1]);
  fs::create_directories(root / "fri_decoders");
  fs::create_directories(root / "fri_robot");
  for (fri::Version v : fri::kAllVersions) {
    const std::string n = fri_test::version_name(v);
    fri::MonitoringData m = fri_test::sample_monitoring(41, v);
    m.io = fri_test::sample_io();
    m.session_state = fri::SessionState::CommandingActive;
    write(root / "fri_decoders" / ("monitoring_" + n), fri_test::encoded(v, m));
    const std::vector<std::uint8_t> cmd = fri_test::encoded(v, fri_test::sample_command());
    write(root / "fri_decoders" / ("command_" + n), cmd);
    std::vector<std::uint8_t> tagged{static_cast<std::uint8_t>(v)};
    tagged.insert(tagged.end(), cmd.begin(), cmd.end());
    write(root / "fri_robot" / ("command_" + n), tagged);
  }
  write(root / "fri_decoders" / "empty", {});
  write(root / "fri_robot" / "version_only", {0});
  std::cout << "seeds written to " << root << "\n";
  return 0;
}
