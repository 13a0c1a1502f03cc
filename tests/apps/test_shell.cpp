// The programs' shell (apps/shell/): the parsers of numbers, addresses and fault specs, the exit codes,
// the report writer, the stop signals and the shared options.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <shell/exit_code.hpp>
#include <shell/fault_spec.hpp>
#include <shell/options.hpp>
#include <shell/parse.hpp>
#include <shell/report_file.hpp>
#include <shell/stop_signal.hpp>

namespace {

TEST(Shell, NumbersAreWholeStringsAndFinite) {
  double d = 0;
  EXPECT_TRUE(shell::parse_number("0.25", d));
  EXPECT_EQ(d, 0.25);
  EXPECT_TRUE(shell::parse_number("-1e-3", d));
  EXPECT_EQ(d, -1e-3);
  for (const char* bad : {"", "1x", " 1", "nan", "inf", "1e999", "0x", "1,5"}) EXPECT_FALSE(shell::parse_number(bad, d)) << bad;
  long long i = 0;
  EXPECT_TRUE(shell::parse_integer("42", i));
  EXPECT_EQ(i, 42);
  EXPECT_TRUE(shell::parse_integer("-7", i));
  EXPECT_EQ(i, -7);
  for (const char* bad : {"", "4.0", "4 ", "x", "99999999999999999999"}) EXPECT_FALSE(shell::parse_integer(bad, i)) << bad;
  std::uint64_t u = 0;
  EXPECT_TRUE(shell::parse_unsigned("18446744073709551615", u));
  EXPECT_EQ(u, 18446744073709551615ull);
  EXPECT_FALSE(shell::parse_unsigned("-1", u));
}

TEST(Shell, AddressesAreIpv4AndAPort) {
  std::string host, why;
  std::uint16_t port = 0;
  ASSERT_TRUE(shell::parse_ipv4_endpoint("127.0.0.1:30200", host, port, why)) << why;
  EXPECT_EQ(host, "127.0.0.1");
  EXPECT_EQ(port, 30200);
  EXPECT_FALSE(shell::parse_ipv4_endpoint("127.0.0.1", host, port, why));
  EXPECT_NE(why.find("expected IPV4:PORT"), std::string::npos) << why;
  EXPECT_FALSE(shell::parse_ipv4_endpoint("127.0.0.1:0", host, port, why));
  EXPECT_NE(why.find("1..65535"), std::string::npos) << why;
  EXPECT_FALSE(shell::parse_ipv4_endpoint("127.0.0.1:70000", host, port, why));
  EXPECT_FALSE(shell::parse_ipv4_endpoint("robot:30200", host, port, why));
  EXPECT_NE(why.find("'robot' is not an IPv4 address"), std::string::npos) << why;
}

TEST(Shell, FaultSpecsFollowTheOneGrammar) {
  shell::FaultSpec s;
  std::string error;
  ASSERT_TRUE(shell::FaultSpec::parse("loss,p=0.05,dir=r2c", s, error)) << error;
  EXPECT_EQ(s.kind(), "loss");
  double p = 0;
  std::string dir;
  EXPECT_TRUE(s.number("p", 0.0, 1.0, 0.0, p, error));
  EXPECT_EQ(p, 0.05);
  EXPECT_TRUE(s.choice("dir", {"r2c", "c2r", "both"}, "both", dir, error));
  EXPECT_EQ(dir, "r2c");
  double start = -1;
  EXPECT_TRUE(s.number("start", 0.0, 1e6, 0.0, start, error));  // absent: the default
  EXPECT_EQ(start, 0.0);
  EXPECT_TRUE(s.finish(error)) << error;
  // A key the kind did not read is refused by finish(), naming it.
  ASSERT_TRUE(shell::FaultSpec::parse("loss,p=0.1,k=3", s, error));
  EXPECT_TRUE(s.number("p", 0.0, 1.0, 0.0, p, error));
  EXPECT_FALSE(s.finish(error));
  EXPECT_EQ(error, "fault 'loss,p=0.1,k=3': loss takes no key 'k'");
  // Grammar errors.
  for (const char* bad : {"", "p=1", "loss,p", "loss,=1", "loss,p=1,p=2"}) {
    EXPECT_FALSE(shell::FaultSpec::parse(bad, s, error)) << bad;
    EXPECT_NE(error.find(std::string("fault '") + bad + "'"), std::string::npos) << error;
  }
  // Value errors name the key and the range.
  ASSERT_TRUE(shell::FaultSpec::parse("burst,k=2.5", s, error));
  long long k = 0;
  EXPECT_FALSE(s.integer("k", 1, 100, 1, k, error));
  EXPECT_NE(error.find("'k' must be a whole number in [1, 100], got '2.5'"), std::string::npos) << error;
  ASSERT_TRUE(shell::FaultSpec::parse("burst", s, error));
  EXPECT_FALSE(s.required_integer("k", 1, 100, k, error));
  EXPECT_NE(error.find("burst needs k=..."), std::string::npos) << error;
}

TEST(Shell, ExitCodesHaveOneMeaningEach) {
  EXPECT_EQ(shell::code(shell::exit_code(loop::RunStatus::Ok)), 0);
  EXPECT_EQ(shell::code(shell::exit_code(loop::RunStatus::Failed)), 1);
  EXPECT_EQ(shell::code(shell::exit_code(loop::RunStatus::Degraded)), 5);
  EXPECT_EQ(shell::code(shell::ExitCode::BadUsage), 2);
  EXPECT_EQ(shell::code(shell::ExitCode::RealtimeSetup), 3);
  EXPECT_EQ(shell::code(shell::ExitCode::IoError), 4);
}

TEST(Shell, TheReportWriterFailsLoudly) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "iiwa_test_shell";
  std::filesystem::create_directories(dir);
  const std::string ok = (dir / "r.json").string();
  EXPECT_EQ(shell::write_report("prog", ok, nlohmann::json{{"a", 1}}), shell::ExitCode::Ok);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(ok)).at("a"), 1);
  std::string error;
  EXPECT_FALSE(shell::write_text_file((dir / "no" / "such" / "r.json").string(), "x", error));
  EXPECT_NE(error.find("cannot write"), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  EXPECT_EQ(shell::write_report("prog", (dir / "no" / "r.json").string(), nlohmann::json{}), shell::ExitCode::IoError);
  if (std::filesystem::exists("/dev/full")) {  // a full disk: the failure shows when the file is closed
    EXPECT_FALSE(shell::write_text_file("/dev/full", std::string(1 << 16, 'x'), error));
    EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  }
  EXPECT_EQ(shell::write_report("prog", "", nlohmann::json{}), shell::ExitCode::Ok);  // no path: nothing
}

TEST(Shell, SigtermRequestsAStop) {
  const std::atomic<bool>& stop = shell::install_stop_signals();
  EXPECT_FALSE(stop.load());
  std::raise(SIGTERM);
  EXPECT_TRUE(stop.load());
  EXPECT_TRUE(shell::stop_requested());
}

TEST(Shell, SharedOptionsParseAndCheck) {
  auto parse = [](std::vector<std::string> args, shell::RealtimeOptions& rt, shell::RunLength& len, double& rate,
                  bool fri) {
    CLI::App app{"t"};
    shell::add_realtime_options(app, rt);
    shell::add_run_length(app, len);
    CLI::Option* r = shell::add_rate_option(app, rate, "rate");
    if (fri) r->check(shell::kFriSendRate);
    args.insert(args.begin(), "prog");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    const auto rc = shell::parse_command_line(app, static_cast<int>(argv.size()), argv.data());
    testing::internal::GetCapturedStdout();
    testing::internal::GetCapturedStderr();
    return rc;
  };
  shell::RealtimeOptions rt;
  shell::RunLength len{10.0, -1};
  double rate = 1000;
  EXPECT_FALSE(parse({"--priority", "90", "--rt", "enforce", "--no-dma-latency", "--duration", "2", "--rate", "500"},
                     rt, len, rate, false));
  EXPECT_EQ(rt.config().priority, 90);
  EXPECT_EQ(rt.config().mode, rt::RtMode::Enforce);
  EXPECT_FALSE(rt.config().dma_latency);
  EXPECT_EQ(len.max_cycles(rate), 1000);
  EXPECT_EQ(parse({"--priority", "100"}, rt, len, rate, false), shell::ExitCode::BadUsage);
  EXPECT_EQ(parse({"--rt", "maybe"}, rt, len, rate, false), shell::ExitCode::BadUsage);
  EXPECT_EQ(parse({"--duration", "1", "--cycles", "5"}, rt, len, rate, false), shell::ExitCode::BadUsage);
  EXPECT_EQ(parse({"--help"}, rt, len, rate, false), shell::ExitCode::Ok);
  EXPECT_FALSE(parse({"--rate", "250"}, rt, len, rate, true));  // 4 ms
  EXPECT_EQ(parse({"--rate", "300"}, rt, len, rate, true), shell::ExitCode::BadUsage);  // 3.33 ms: not FRI's
  EXPECT_EQ(parse({"--rate", "5"}, rt, len, rate, true), shell::ExitCode::BadUsage);
  shell::RunLength forever;
  EXPECT_EQ(forever.max_cycles(1000), -1);
  forever.cycles = 7;
  EXPECT_EQ(forever.max_cycles(1000), 7);
}

}  // namespace
