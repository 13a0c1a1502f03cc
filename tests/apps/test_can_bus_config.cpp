// The bus configuration file of iiwa-mpc --transport can (apps/iiwa_mpc/can_bus_config.hpp): the example
// file, per-node identities and the layout, and every bad input named with the file and the key.
#include <gtest/gtest.h>

#include <task/config_reader.hpp>
#include <vector>

#include "../../apps/iiwa_mpc/can_bus_config.hpp"

namespace {
std::string error_of(const std::string& text) {
  loop::CanTransportConfig c;
  try {
    iiwa_mpc::read_can_bus_config(text, "bus.yaml", c);
  } catch (const task::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CanBusConfig, TheExampleIsThisProjectsDrives) {
  loop::CanTransportConfig c, defaults;
  c.product_code.fill(0);
  iiwa_mpc::read_can_bus_config_file(IIWA_CAN_BUS_EXAMPLE, c);
  EXPECT_EQ(c.layout, loop::CanLayout::Shared);
  // Every node of the bus (the iiwa's seven; the arrays hold kMaxDrives) is this project's drive.
  const auto n = static_cast<std::size_t>(c.drives);
  auto first_n = [n](const auto& a) { return std::vector<std::uint32_t>(a.begin(), a.begin() + static_cast<long>(n)); };
  EXPECT_EQ(n, 7u);
  EXPECT_EQ(first_n(c.product_code), first_n(defaults.product_code));
  EXPECT_EQ(first_n(c.device_type), first_n(defaults.device_type));
  EXPECT_EQ(first_n(c.vendor_id), first_n(defaults.vendor_id));
}

TEST(CanBusConfig, NodesAreTheRobotsJoints) {
  loop::CanTransportConfig c;
  c.drives = 6;  // the UR5's bus: node 7 is not one of its nodes
  EXPECT_NO_THROW(iiwa_mpc::read_can_bus_config("nodes:\n  \"6\": {vendor_id: 1}\n", "b.yaml", c));
  EXPECT_EQ(c.vendor_id[5], 1u);
  try {
    iiwa_mpc::read_can_bus_config("nodes:\n  \"7\": {vendor_id: 1}\n", "b.yaml", c);
    ADD_FAILURE() << "node 7 of a six-node bus accepted";
  } catch (const task::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nodes.7"), std::string::npos) << e.what();
  }
}

TEST(CanBusConfig, PerNodeIdentityAndLayout) {
  loop::CanTransportConfig c;
  iiwa_mpc::read_can_bus_config("layout: per_node\nnodes:\n  \"3\": {vendor_id: 0x000000AB, product_code: 17}\n", "b.yaml", c);
  EXPECT_EQ(c.layout, loop::CanLayout::PerNode);
  EXPECT_EQ(c.vendor_id[2], 0xABu);
  EXPECT_EQ(c.product_code[2], 17u);
  EXPECT_EQ(c.product_code[1], can::kOurDriveProductCode);  // left out: this project's drive
  EXPECT_EQ(c.device_type[2], can::kOurDriveDeviceType);
}

TEST(CanBusConfig, BadInputIsNamedWithFileAndKey) {
  EXPECT_NE(error_of("layout: ring\n").find("bus.yaml"), std::string::npos);
  EXPECT_NE(error_of("layout: ring\n").find("layout"), std::string::npos);
  EXPECT_NE(error_of("nodes:\n  \"8\": {vendor_id: 1}\n").find("nodes.8"), std::string::npos);
  EXPECT_NE(error_of("nodes:\n  \"2\": {vendor: 1}\n").find("nodes.2.vendor"), std::string::npos);
  EXPECT_NE(error_of("nodes:\n  \"2\": {product_code: 0x100000000}\n").find("nodes.2.product_code"), std::string::npos);
  EXPECT_NE(error_of("nodes:\n  \"2\": {product_code: -1}\n").find("nodes.2.product_code"), std::string::npos);
  EXPECT_NE(error_of("sdo_timeout: 3\n").find("sdo_timeout"), std::string::npos);
  EXPECT_EQ(error_of("layout: shared\n"), "");
  EXPECT_EQ(error_of("layout: cia402\n"), "");
}
