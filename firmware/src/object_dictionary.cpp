// The drive's object dictionary and its SDO server (CiA 301 expedited transfer; segmented and block
// transfers are answered with an abort). Objects (index:sub, type, access):
//   0x1000 device type  U32 ro  0x00020192 (CiA 402, servo drive)
//   0x1001 error register U8 ro         0x1006 communication cycle period U32 rw (us, 0 = no watchdog)
//   0x1017 producer heartbeat time U16 rw (ms)    0x2000 watchdog cycles U8 rw (1..100)
//   0x2001 quick stop damping U32 rw (mN m s/rad, <= 1e6)
//   0x603F error code U16 ro   0x6040 controlword U16 rw   0x6041 statusword U16 ro
//   0x605A quick stop option code I16 rw (2 only)   0x6060 modes of operation I8 rw (10 only; not while
//   enabled)   0x6061 modes of operation display I8 ro   0x6064 position actual I32 ro
//   0x6071 target torque I16 rw   0x6072 max torque U16 rw (<= 30000)   0x6076 motor rated torque U32 ro
//   (mN m)   0x6077 torque actual I16 ro   0x6087 torque slope U32 rw (> 0)   0x608F:1 encoder
//   increments U32 ro, 0x608F:2 motor revolutions U32 ro (1), 0x608F:0 entries U8 ro (2)
#include <cmath>

#include "firmware/drive.hpp"

namespace firmware {

using namespace can;

namespace {
constexpr std::uint32_t kDeviceType = 0x00020192;
}

std::uint32_t Drive::od_read(ObjectId o, int& size, std::uint32_t& v) const noexcept {
  auto sub0 = [&](int n, std::uint32_t value) {
    if (o.sub != 0) return kAbortNoSubIndex;
    size = n;
    v = value;
    return 0u;
  };
  switch (o.index) {
    case 0x1000: return sub0(4, kDeviceType);
    case 0x1001: return sub0(1, error_register_);
    case 0x1006: return sub0(4, cycle_us_);
    case 0x1017: return sub0(2, heartbeat_ms_);
    case 0x2000: return sub0(1, watchdog_cycles_);
    case 0x2001: return sub0(4, damping_mnms_);
    case 0x603F: return sub0(2, error_code_);
    case 0x6040: return sub0(2, psm_.last_controlword());
    case 0x6041: return sub0(2, statusword());
    case 0x605A: return sub0(2, static_cast<std::uint16_t>(quick_stop_option_));
    case 0x6060:
    case 0x6061: return sub0(1, static_cast<std::uint8_t>(mode_));
    case 0x6064: return sub0(4, static_cast<std::uint32_t>(counts_));
    case 0x6071: return sub0(2, static_cast<std::uint16_t>(target_raw_));
    case 0x6072: return sub0(2, max_torque_);
    case 0x6076: return sub0(4, static_cast<std::uint32_t>(std::lround(cfg_.rated_torque_nm * 1000.0)));
    case 0x6077: return sub0(2, static_cast<std::uint16_t>(torque_to_raw(out_nm_, lsb_)));
    case 0x6087: return sub0(4, slope_);
    case 0x608F:
      if (o.sub == 0) { size = 1; v = 2; return 0; }
      if (o.sub == 1) { size = 4; v = kCountsPerRev; return 0; }
      if (o.sub == 2) { size = 4; v = 1; return 0; }
      return kAbortNoSubIndex;
    default: return kAbortNoObject;
  }
}

std::uint32_t Drive::od_write(ObjectId o, int size, std::uint32_t v) noexcept {
  int have = 0;
  std::uint32_t old = 0;
  if (const std::uint32_t a = od_read(o, have, old); a != 0) return a;
  if (size != 0 && size != have) return kAbortLength;
  const bool enabled = psm_.power_enabled();
  switch (o.index) {
    case 0x1006: cycle_us_ = v; return 0;
    case 0x1017:
      heartbeat_ms_ = static_cast<std::uint16_t>(v);
      next_hb_us_ = hal_.clock.micros() + heartbeat_ms_ * 1000u + cfg_.node * cycle_us_;
      return 0;
    case 0x2000:
      if (v < 1 || v > 100) return kAbortValueRange;
      watchdog_cycles_ = static_cast<std::uint8_t>(v);
      return 0;
    case 0x2001:
      if (v > 1'000'000) return kAbortValueHigh;
      damping_mnms_ = v;
      return 0;
    case 0x6040: apply_controlword(static_cast<std::uint16_t>(v)); return 0;
    case 0x605A:
      if (static_cast<std::int16_t>(v) != kQuickStopOptionStopThenDisable) return kAbortValueRange;
      quick_stop_option_ = static_cast<std::int16_t>(v);
      return 0;
    case 0x6060:
      if (static_cast<std::int8_t>(v) != kModeCyclicSyncTorque) return kAbortValueRange;
      if (enabled) return kAbortDeviceState;
      mode_ = static_cast<std::int8_t>(v);
      return 0;
    case 0x6071: target_raw_ = static_cast<std::int16_t>(v); return 0;
    case 0x6072:
      if (v > static_cast<std::uint32_t>(kTorqueFullScale)) return kAbortValueHigh;
      max_torque_ = static_cast<std::uint16_t>(v);
      return 0;
    case 0x6087:
      if (v == 0) return kAbortValueRange;
      slope_ = v;
      return 0;
    default: return kAbortReadOnly;
  }
}

void Drive::on_sdo(const Frame& f) noexcept {
  if (nmt_ == NmtState::Stopped) return;  // no SDO in STOPPED
  if (f.len != kSdoLen) {
    ++counters_.malformed;
    return;
  }
  ++counters_.sdo_requests;
  const Sdo req = decode_sdo(f);
  Sdo res;
  res.object = req.object;
  std::uint32_t abort = 0;
  const std::uint8_t ccs = req.cs >> 5;
  if (ccs == 1) {  // initiate download
    if ((req.cs & 0x02) == 0) {
      abort = kAbortUnsupported;  // segmented transfer: not offered
    } else {
      const int size = (req.cs & 0x01) != 0 ? sdo_expedited_size(req.cs) : 0;
      std::uint32_t value = req.value;
      if (size > 0 && size < 4) value &= (1u << (8 * size)) - 1u;
      abort = od_write(req.object, size, value);
      res.cs = kSdoDownloadResponse;
    }
  } else if (ccs == 2) {  // initiate upload
    int size = 0;
    std::uint32_t value = 0;
    abort = od_read(req.object, size, value);
    res.cs = sdo_upload_response_cs(size);
    res.value = value;
  } else if (ccs == 4) {
    return;  // the client aborted: nothing to answer
  } else {
    abort = kAbortCommand;
  }
  if (abort != 0) {
    ++counters_.sdo_aborts;
    res.cs = kSdoAbort;
    res.value = abort;
  }
  send(encode_sdo(kIdSdoTxBase + cfg_.node, res));
}

}  // namespace firmware
