// The ISA path rule of the dispatcher (shell/isa_choice.hpp) on made-up feature sets: the CPUs this
// machine is not (no AVX-512, no AVX2, one feature missing).
#include <gtest/gtest.h>

#include <shell/exit_code.hpp>
#include <shell/isa_choice.hpp>
#include <string>

namespace {

struct Cpu {
  shell::IsaFeature f[4] = {{"avx2", true}, {"fma", true}, {"avx512f", true}, {"avx512bw", true}};
};
const shell::IsaPathSpec kPaths[2] = {{"avx512", "x86-64-v4", 4}, {"avx2", "x86-64-v3", 2}};

shell::IsaChoice choose(const Cpu& cpu, const char* wanted) { return shell::choose_isa_path(wanted, cpu.f, kPaths, 2); }

}  // namespace

TEST(IsaChoice, AutoTakesTheBestPathTheCpuHas) {
  Cpu cpu;
  EXPECT_EQ(choose(cpu, nullptr).path, 0);
  EXPECT_EQ(choose(cpu, "auto").path, 0);
  cpu.f[3].present = false;  // AVX-512 F without BW
  EXPECT_EQ(choose(cpu, nullptr).path, 1);
}

TEST(IsaChoice, ACpuWithoutAnyPathIsRefusedNamingTheFeature) {
  Cpu cpu;
  cpu.f[1].present = false;
  cpu.f[2].present = false;
  const shell::IsaChoice c = choose(cpu, nullptr);
  EXPECT_EQ(c.path, -1);
  EXPECT_EQ(c.exit_code, shell::code(shell::ExitCode::Failed));
  EXPECT_NE(std::string(c.message).find("lacks fma"), std::string::npos) << c.message;
  EXPECT_NE(std::string(c.message).find("x86-64-v3"), std::string::npos) << c.message;
}

TEST(IsaChoice, ForcingAPathTheCpuLacksIsRefused) {
  Cpu cpu;
  cpu.f[2].present = false;
  const shell::IsaChoice c = choose(cpu, "avx512");
  EXPECT_EQ(c.path, -1);
  EXPECT_EQ(c.exit_code, shell::code(shell::ExitCode::BadUsage));
  EXPECT_NE(std::string(c.message).find("--isa avx512: this CPU lacks avx512f"), std::string::npos) << c.message;
  EXPECT_EQ(choose(cpu, "avx2").path, 1);
}

TEST(IsaChoice, AnUnknownPathIsRefusedListingThePaths) {
  const shell::IsaChoice c = choose(Cpu{}, "sse2");
  EXPECT_EQ(c.path, -1);
  EXPECT_EQ(c.exit_code, shell::code(shell::ExitCode::BadUsage));
  EXPECT_STREQ(c.message, "--isa 'sse2' is not a path of this program (auto, avx512, avx2)");
}
