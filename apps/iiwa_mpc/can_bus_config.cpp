// The bus configuration file (can_bus_config.hpp).
#include "can_bus_config.hpp"

#include <algorithm>
#include <task/config_reader.hpp>

namespace iiwa_mpc {

namespace {
void read(const task::ConfigDocument& doc, loop::CanTransportConfig& c) {
  task::Section top = doc.top();
  const std::string layout = top.choice("layout", {"shared", "per_node", "cia402"}, "shared");
  c.layout = layout == "shared" ? loop::CanLayout::Shared : layout == "per_node" ? loop::CanLayout::PerNode : loop::CanLayout::Cia402;
  if (top.has("nodes")) {
    task::Section nodes = top.child("nodes");
    for (int n = 1; n <= std::clamp(c.drives, 0, can::kMaxDrives); ++n) {
      const std::string key = std::to_string(n);
      if (!nodes.has(key)) continue;
      task::Section s = nodes.child(key);
      const auto j = static_cast<std::size_t>(n - 1);
      c.device_type[j] = static_cast<std::uint32_t>(s.integer_or("device_type", 0, 0xFFFFFFFFL, c.device_type[j]));
      c.vendor_id[j] = static_cast<std::uint32_t>(s.integer_or("vendor_id", 0, 0xFFFFFFFFL, c.vendor_id[j]));
      c.product_code[j] = static_cast<std::uint32_t>(s.integer_or("product_code", 0, 0xFFFFFFFFL, c.product_code[j]));
      s.finish();
    }
    nodes.finish();  // a node outside 1..N (the robot's joints) is an unknown key
  }
  top.finish();
}
}  // namespace

void read_can_bus_config(const std::string& text, const std::string& source, loop::CanTransportConfig& c) {
  read(task::ConfigDocument(text, source), c);
}

void read_can_bus_config_file(const std::string& path, loop::CanTransportConfig& c) {
  read(task::ConfigDocument::from_file(path), c);
}

}  // namespace iiwa_mpc
