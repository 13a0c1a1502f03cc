// LogWriter: header + one formatted line per record, everything drained and flushed at stop(),
// drops counted by the ring when the writer cannot keep up, bad path reported.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "rt/log_writer.hpp"
#include "run_command.hpp"

namespace {

struct Rec {
  int a;
  double b;
};

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void fmt(const Rec& r, std::string& line) { line += std::to_string(r.a) + "," + std::to_string(int(r.b * 10)); }

TEST(LogWriter, WritesHeaderAndEveryRecordThenFlushesAtStop) {
  const auto dir = testing_support::fresh_dir("logwriter");
  const std::string path = (dir / "log.csv").string();
  rt::SpscRing<Rec> ring(256);
  rt::LogWriter<Rec> log(ring, path, "a,b10", fmt, {std::chrono::microseconds(200), -1});
  std::string err;
  ASSERT_TRUE(log.start(err)) << err;
  int pushed = 0;
  for (int i = 0; i < 5000; ++i) {
    while (!ring.push(Rec{i, i + 0.5})) std::this_thread::yield();
    ++pushed;
  }
  log.stop();
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 5001u);
  EXPECT_EQ(lines[0], "a,b10");
  EXPECT_EQ(lines[1], "0,5");
  EXPECT_EQ(lines[5000], "4999,49995");
  EXPECT_EQ(log.written(), 5000u);
  EXPECT_FALSE(log.write_failed());
}

TEST(LogWriter, StopDrainsWhatIsLeftAndRingCountsDrops) {
  const auto dir = testing_support::fresh_dir("logwriter2");
  const std::string path = (dir / "log.csv").string();
  rt::SpscRing<Rec> ring(8);
  for (int i = 0; i < 10; ++i) ring.push(Rec{i, 0});  // writer not started yet: 2 dropped
  EXPECT_EQ(ring.drops(), 2u);
  rt::LogWriter<Rec> log(ring, path, "", fmt);
  std::string err;
  ASSERT_TRUE(log.start(err)) << err;
  log.stop();
  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), 8u);  // no header requested
  EXPECT_EQ(lines.back(), "7,0");
}

TEST(LogWriter, ReportsAFileThatCannotBeOpened) {
  rt::SpscRing<Rec> ring(8);
  rt::LogWriter<Rec> log(ring, "/nonexistent-dir/x.csv", "h", fmt);
  std::string err;
  EXPECT_FALSE(log.start(err));
  EXPECT_NE(err.find("/nonexistent-dir/x.csv"), std::string::npos);
  log.stop();  // harmless
}

}  // namespace
