// IoValue / IoList helpers: names without heap, the value rule of each IO type.
#include "fri/messages.hpp"

#include <algorithm>
#include <cstring>

namespace fri {

std::string_view IoValue::name_view() const noexcept {
  return std::string_view(name.data(), strnlen(name.data(), name.size()));
}

bool IoValue::set_name(std::string_view n) noexcept {
  if (n.size() > kMaxNameLength) return false;
  name.fill('\0');
  std::copy(n.begin(), n.end(), name.begin());
  return true;
}

namespace {
IoValue make(std::string_view name, IoType type, IoDirection dir) noexcept {
  IoValue v;
  v.set_name(name.substr(0, kMaxNameLength));
  v.type = type;
  v.direction = dir;
  return v;
}
}  // namespace

IoValue IoValue::boolean(std::string_view name, IoDirection dir, bool value) noexcept {
  IoValue v = make(name, IoType::Boolean, dir);
  v.has_digital = true;
  v.digital = value ? 1 : 0;
  return v;
}

IoValue IoValue::digital_value(std::string_view name, IoDirection dir, std::uint64_t value) noexcept {
  IoValue v = make(name, IoType::Digital, dir);
  v.has_digital = true;
  v.digital = value;
  return v;
}

IoValue IoValue::analog_value(std::string_view name, IoDirection dir, double value) noexcept {
  IoValue v = make(name, IoType::Analog, dir);
  v.has_analog = true;
  v.analog = value;
  return v;
}

bool io_value_consistent(const IoValue& v) noexcept {
  if (static_cast<int>(v.type) > kMaxIoType || static_cast<int>(v.direction) > kMaxIoDirection) return false;
  switch (v.type) {
    case IoType::Boolean: return v.has_digital && !v.has_analog && v.digital <= 1;
    case IoType::Digital: return v.has_digital && !v.has_analog;
    case IoType::Analog: return v.has_analog && !v.has_digital;
  }
  return false;
}

bool operator==(const IoValue& a, const IoValue& b) noexcept {
  return a.name == b.name && a.type == b.type && a.direction == b.direction && a.has_digital == b.has_digital &&
         a.digital == b.digital && a.has_analog == b.has_analog &&
         (a.analog == b.analog || (!a.has_analog && !b.has_analog));
}

bool IoList::add(const IoValue& v) noexcept {
  if (count >= kMaxIoValues) return false;
  values[count++] = v;
  return true;
}

const IoValue* IoList::find(std::string_view n) const noexcept {
  for (std::size_t i = 0; i < count && i < kMaxIoValues; ++i)
    if (values[i].name_view() == n) return &values[i];
  return nullptr;
}

IoValue* IoList::find(std::string_view n) noexcept {
  return const_cast<IoValue*>(static_cast<const IoList&>(*this).find(n));
}

bool operator==(const IoList& a, const IoList& b) noexcept {
  if (a.count != b.count) return false;
  for (std::size_t i = 0; i < a.count && i < kMaxIoValues; ++i)
    if (!(a.values[i] == b.values[i])) return false;
  return true;
}

}  // namespace fri
