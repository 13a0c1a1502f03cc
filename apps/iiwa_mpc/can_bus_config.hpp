// The bus configuration file of `iiwa-mpc --transport can --can-bus-config FILE` (CiA 302 style: what
// the master expects on the bus and what it configures). YAML, read strictly (task/config_reader.hpp):
//
//   layout: shared            # shared: one command frame for all drives (fits 1 kHz) | per_node |
//                             # cia402 (drives with CiA 402-style fixed mappings; loop/can_transport.hpp)
//   nodes:                    # optional; a node or key left out keeps this project's drive's value
//     "3": {device_type: 0x00020192, vendor_id: 0x00000000, product_code: 0x00140402}
//
// The master compares 0x1000, 0x1018:1 and 0x1018:2 of every node with these values at start-up and
// refuses a mismatch naming node, object and both values. Errors (unknown key, a node outside 1..N, the
// robot's joints = c.drives as set before reading, a value outside UNSIGNED32, an unknown layout) throw
// task::ConfigError naming the file and the key.
#pragma once

#include <loop/can_transport.hpp>
#include <string>

namespace iiwa_mpc {

void read_can_bus_config(const std::string& text, const std::string& source, loop::CanTransportConfig& c);
void read_can_bus_config_file(const std::string& path, loop::CanTransportConfig& c);

}  // namespace iiwa_mpc
