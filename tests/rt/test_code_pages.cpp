// rt::move_code_to_anonymous_pages: afterwards no mapping of the executable is file-backed, the moved
// code still runs, read-only data and written data keep their values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include <rt/code_pages.hpp>

namespace {

const double kTable[4] = {1.5, -2.25, 3.125, 1e-300};  // .rodata
int g_written = 41;                                   // .data, written before the move

// Private mappings whose path is this executable (file-backed).
int file_mappings_of_exe() {
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return -1;
  exe[n] = '\0';
  std::ifstream maps("/proc/self/maps");
  int count = 0;
  for (std::string line; std::getline(maps, line);) {
    const auto at = line.find('/');
    if (at != std::string::npos && line.substr(at) == exe) ++count;
  }
  return count;
}

__attribute__((noinline)) double weighted(int k) { return kTable[k % 4] * (k + 1); }

}  // namespace

TEST(CodePages, MovesEveryMappingOfTheExecutable) {
  ASSERT_GT(file_mappings_of_exe(), 0);
  g_written = 42;
  const double before = weighted(2);
  const rt::CodePagesResult r = rt::move_code_to_anonymous_pages();
  ASSERT_TRUE(r.ok) << r.detail;
  EXPECT_GT(r.mappings, 0);
  EXPECT_GT(r.bytes, 0u);
  EXPECT_EQ(file_mappings_of_exe(), 0);
  EXPECT_EQ(weighted(2), before);
  EXPECT_EQ(kTable[3], 1e-300);
  EXPECT_EQ(g_written, 42);
  g_written = 43;  // the data copy stays writable
  EXPECT_EQ(g_written, 43);
  // A second call finds nothing left to move and says so.
  const rt::CodePagesResult again = rt::move_code_to_anonymous_pages();
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.detail.find("no mapping"), std::string::npos) << again.detail;
}

// A test is built once: no start-up moved its pages, and the report says so.
TEST(CodePages, AProgramBuiltOnceReportsNoStartUpMove) {
  const rt::CodePagesAtStart s = rt::code_pages_at_start();
  EXPECT_FALSE(s.by_start_up());
  EXPECT_FALSE(s.moved());
  EXPECT_STREQ(s.state(), "file (built once)");
  EXPECT_FALSE(rt::move_code_at_start(false));  // only the ISA dispatcher records a start-up move
}
