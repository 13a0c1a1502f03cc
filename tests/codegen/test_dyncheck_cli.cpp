// iiwa-dyncheck on bad reference files: a clear message and exit 2, never a crash; and a
// wrong value is detected (exit 1).
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing_support::run_command;

json reference() {
  std::ifstream in(REFERENCE_FILE);
  return json::parse(in);
}

class DyncheckCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_support::fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  testing_support::CommandResult check_text(const std::string& text) {
    testing_support::write_text(dir_ / "ref.json", text);
    return run_command(std::string(DYNCHECK_EXE) + " " + (dir_ / "ref.json").string());
  }
  testing_support::CommandResult check(const json& j) { return check_text(j.dump()); }
  fs::path dir_;
};

TEST_F(DyncheckCli, PublicReferencePasses) {
  const auto r = run_command(std::string(DYNCHECK_EXE) + " " + REFERENCE_FILE);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("daba_dq"), std::string::npos);
  EXPECT_NE(r.output.find("node_derivatives.daba_dq"), std::string::npos);
  EXPECT_NE(r.output.find("node_derivatives.ee_jacobian"), std::string::npos);
  EXPECT_NE(r.output.find("PASS"), std::string::npos);
}

TEST_F(DyncheckCli, MissingFile) {
  const auto r = run_command(std::string(DYNCHECK_EXE) + " " + (dir_ / "none.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot open"), std::string::npos) << r.output;
}

TEST_F(DyncheckCli, MalformedJson) {
  const auto r = check_text("{\"header\": [1, 2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("malformed JSON"), std::string::npos) << r.output;
}

TEST_F(DyncheckCli, MissingKey) {
  json j = reference();
  j["samples"][3].erase("daba_dv");
  const auto r = check(j);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("samples[3]: missing key 'daba_dv'"), std::string::npos) << r.output;
}

TEST_F(DyncheckCli, WrongShape) {
  json j = reference();
  j["samples"][0]["M"][2] = json::array({1.0, 2.0});
  const auto r = check(j);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("samples[0].M[2] must be an array of 7 numbers"), std::string::npos) << r.output;
}

TEST_F(DyncheckCli, NotANumber) {
  json j = reference();
  j["samples"][1]["q"][4] = "zero";
  const auto r = check(j);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("samples[1].q[4] is not a number"), std::string::npos) << r.output;
}

TEST_F(DyncheckCli, OtherModel) {
  json j = reference();
  j["header"]["joint_names"][2] = "B3";
  const auto r = check(j);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("joint_names[2]"), std::string::npos) << r.output;
  j = reference();
  j["header"]["armature"][0] = 0.2;
  EXPECT_EQ(check(j).exit_code, 2);
}

TEST_F(DyncheckCli, EmptySamples) {
  json j = reference();
  j["samples"] = json::array();
  EXPECT_EQ(check(j).exit_code, 2);
}

TEST_F(DyncheckCli, WrongValueIsDetected) {
  json j = reference();
  j["samples"][5]["daba_dq"][1][4] = j["samples"][5]["daba_dq"][1][4].get<double>() + 1e-7;
  const auto r = check(j);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("FAIL"), std::string::npos);
}

}  // namespace
