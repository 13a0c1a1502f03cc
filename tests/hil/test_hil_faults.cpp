// Faults of the HIL run (tools/hil/run.sh): each one must stop within its timeout, exit non-zero,
// say what went wrong (which step or boot stage, why, and the last console lines when the guest hung,
// panicked or stopped early) and leave no qemu process behind. Every test except the missing kernel
// boots the real VM with a short plan.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;
using testing_support::run_command;

struct HilRun {
  int exit_code;
  std::string output;
  fs::path out;
};

// env: assignments put before the command (NAME=value ...).
HilRun hil(const std::string& name, const std::string& args, const std::string& env = "") {
  const fs::path out = fs::path(HIL_TEST_DIR) / name;
  const auto r = run_command(env + " " + HIL_RUN + " --build " HIL_BUILD_DIR " --out " + out.string() + " " + args);
  return {r.exit_code, r.output, out};
}

// The qemu of that run is gone (its pidfile names it).
void expect_no_qemu_left(const HilRun& r) {
  std::ifstream f(r.out / "work" / "qemu.pid");
  long pid = 0;
  if (!(f >> pid)) return;  // qemu never started
  const bool alive = ::kill(static_cast<pid_t>(pid), 0) == 0;
  std::string comm;
  std::ifstream(("/proc/" + std::to_string(pid) + "/comm")) >> comm;
  EXPECT_FALSE(alive && comm.rfind("qemu", 0) == 0) << "qemu (pid " << pid << ") still running";
}

void expect_has(const HilRun& r, const std::string& needle) {
  EXPECT_NE(r.output.find(needle), std::string::npos) << "missing '" << needle << "' in:\n" << r.output;
}

TEST(HilFaults, MissingKernelImage) {
  const HilRun r = hil("fault-no-kernel", "--kernel /nonexistent/vmlinux --steps kernel");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "kernel image /nonexistent/vmlinux missing");
  expect_no_qemu_left(r);
}

TEST(HilFaults, UnknownAcceleratorIsRefused) {
  const HilRun r = hil("fault-accel", "--steps kernel", "HIL_ACCEL=xen");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "HIL_ACCEL must be auto, kvm or tcg (got 'xen')");
  expect_no_qemu_left(r);
}

TEST(HilFaults, HungGuestIsKilledAtTheTimeoutWithItsLastConsoleLines) {
  const HilRun r = hil("fault-hang", "--inject hang --timeout 25 --steps kernel");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "did not finish within 25 s");
  expect_has(r, "last console lines");
  expect_has(r, "last progress: HIL-INJECT hang");
  expect_no_qemu_left(r);
}

TEST(HilFaults, KernelPanicIsReported) {
  const HilRun r = hil("fault-panic", "--inject panic --timeout 120 --steps kernel");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "the guest kernel panicked");
  expect_has(r, "last console lines");
  expect_no_qemu_left(r);
}

TEST(HilFaults, ModuleThatFailsToLoadIsNamed) {
  const HilRun r = hil("fault-module", "--inject module:vcan --timeout 120 --steps kernel");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "module vcan.ko failed to load");
  expect_no_qemu_left(r);
}

TEST(HilFaults, FailingStepIsNamedWithItsReasonAndTheOthersStillReport) {
  const HilRun r = hil("fault-step", "--timeout 120 --steps kernel --extra-step " HIL_FIXTURE_DIR "/failing_step.sh");
  EXPECT_NE(r.exit_code, 0);
  expect_has(r, "step failing_step FAILED: ip link set can9 up");
  const auto s = nlohmann::json::parse(std::ifstream(r.out / "summary.json"), nullptr, false);
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s.at("status"), "failed");
  EXPECT_EQ(s.at("failed_steps"), nlohmann::json::array({"failing_step"}));
  EXPECT_TRUE(s.at("steps").at("kernel").at("ok").get<bool>());
  EXPECT_TRUE(s.at("preempt_rt").get<bool>());
  expect_no_qemu_left(r);
}

}  // namespace
