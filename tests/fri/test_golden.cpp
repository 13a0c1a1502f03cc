// Golden datagrams, one per version and direction, written byte by byte from KUKA's layout
// (fri/proto/fri_<version>.proto: keys are field << 3 | wire type; 0 varint, 1 fixed64, 2
// length-delimited; doubles little-endian IEEE 754). Repeated scalars (joint values, wrench
// elements, drive states) are packed: nanopb always packs them. KUKA's 0.2.8 encoders write them
// unpacked (one key per value); both are valid proto2, KUKA's callback decoders read packed arrays
// and ours read both (the KukaStyleUnpacked* tests). Our encoder must produce exactly these
// bytes from the structs below, and our decoder must read the structs back from them. The 2.7 frames' CRCs were computed with zlib's
// crc32 over the message bytes shown (the CRC itself is checked on zlib's known vector in
// test_framing.cpp).
#include <gtest/gtest.h>

#include <vector>

#include "compare.hpp"
#include "fri/codec.hpp"
#include "wire.hpp"

using namespace fri;

namespace {

// 1.15 monitoring: 247 bytes
const std::vector<std::uint8_t> kMon_1_15 = {
    0x0a, 0x09,  // header: field 1, length-delimited, 9 bytes
      0x08, 0xc2, 0xa2, 0x91, 0x01,  // messageIdentifier 0x245142 = 2380098 (key 0x08: field 1, varint)
      0x10, 0x01,  // sequenceCounter = 1 (key 0x10: field 2, varint)
      0x18, 0x00,  // reflectedSequenceCounter = 0 (key 0x18: field 3, varint)
    0x12, 0x11,  // robotInfo: field 2, length-delimited, 17 bytes
      0x08, 0x07,  // numberOfJoints = 7 (key 0x08: field 1, varint)
      0x10, 0x00,  // safetyState = 0 (key 0x10: field 2, varint)
      0x2a, 0x07,  // driveState: field 5 packed, length-delimited, 7 bytes = one varint per joint
        0x02, 0x02, 0x02, 0x02, 0x02, 0x02, 0x02,  // driveState[0..6] = 2 each
      0x30, 0x02,  // operationMode = 2 (key 0x30: field 6, varint)
      0x38, 0x02,  // controlMode = 2 (key 0x38: field 7, varint)
    0x1a, 0xc8, 0x01,  // monitorData: field 3, length-delimited, 200 bytes
      0x0a, 0x3a,  // measuredJointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x12, 0x3a,  // measuredTorque: field 2, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[0] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0xbf,  // value[6] -1.0
      0x1a, 0x3a,  // commandedJointPosition (1.x only): field 3, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x42, 0x0b,  // readIORequest[0]: field 8, length-delimited, 11 bytes
        0x0a, 0x03, 0x49, 0x6e, 0x31,  // name "In1" (field 1, length 3)
        0x10, 0x00,  // type BOOLEAN = 0 (key 0x10: field 2, varint)
        0x18, 0x00,  // direction INPUT = 0 (key 0x18: field 3, varint)
        0x20, 0x01,  // digitalValue = 1 (key 0x20: field 4, varint)
      0x7a, 0x05,  // timestamp: field 15, length-delimited, 5 bytes
        0x08, 0x01,  // sec = 1 (key 0x08: field 1, varint)
        0x10, 0x88, 0x27,  // nanosec = 5000 (key 0x10: field 2, varint)
    0x22, 0x08,  // connectionInfo: field 4, length-delimited, 8 bytes
      0x08, 0x01,  // sessionState MONITORING_WAIT = 1 (key 0x08: field 1, varint)
      0x10, 0x00,  // quality POOR = 0 (key 0x10: field 2, varint)
      0x18, 0x01,  // sendPeriod (ms) = 1 (key 0x18: field 3, varint)
      0x20, 0x01,  // receiveMultiplier = 1 (key 0x20: field 4, varint)
    0x2a, 0x02,  // ipoData: field 5, length-delimited, 2 bytes
      0x50, 0x03,  // clientCommandMode TORQUE = 3 (key 0x50: field 10, varint)
};

// 2.5 monitoring: 258 bytes
const std::vector<std::uint8_t> kMon_2_5 = {
    0x0a, 0x0a,  // header: field 1, length-delimited, 10 bytes
      0x08, 0xc2, 0xa2, 0x91, 0x01,  // messageIdentifier 0x245142 = 2380098 (key 0x08: field 1, varint)
      0x10, 0xac, 0x02,  // sequenceCounter = 300 (key 0x10: field 2, varint)
      0x18, 0x07,  // reflectedSequenceCounter = 7 (key 0x18: field 3, varint)
    0x12, 0x11,  // robotInfo: field 2, length-delimited, 17 bytes
      0x08, 0x07,  // numberOfJoints = 7 (key 0x08: field 1, varint)
      0x10, 0x01,  // safetyState = 1 (key 0x10: field 2, varint)
      0x2a, 0x07,  // driveState: field 5 packed, length-delimited, 7 bytes = one varint per joint
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // driveState[0..6] = 0 each
      0x30, 0x00,  // operationMode = 0 (key 0x30: field 6, varint)
      0x38, 0x00,  // controlMode = 0 (key 0x38: field 7, varint)
    0x1a, 0x8b, 0x01,  // monitorData: field 3, length-delimited, 139 bytes
      0x0a, 0x3a,  // measuredJointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x12, 0x3a,  // measuredTorque: field 2, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[0] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x42, 0x11,  // readIORequest[0]: field 8, length-delimited, 17 bytes
        0x0a, 0x02, 0x41, 0x4f,  // name "AO" (field 1, length 2)
        0x10, 0x02,  // type ANALOG = 2 (key 0x10: field 2, varint)
        0x18, 0x01,  // direction OUTPUT = 1 (key 0x18: field 3, varint)
        0x29, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f,  // analogValue 0.5 (key 0x29: field 5, fixed64)
    0x22, 0x08,  // connectionInfo: field 4, length-delimited, 8 bytes
      0x08, 0x04,  // sessionState COMMANDING_ACTIVE = 4 (key 0x08: field 1, varint)
      0x10, 0x03,  // quality EXCELLENT = 3 (key 0x10: field 2, varint)
      0x18, 0x02,  // sendPeriod (ms) = 2 (key 0x18: field 3, varint)
      0x20, 0x01,  // receiveMultiplier = 1 (key 0x20: field 4, varint)
    0x2a, 0x49,  // ipoData: field 5, length-delimited, 73 bytes
      0x0a, 0x3a,  // jointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x50, 0x01,  // clientCommandMode JOINT_POSITION = 1 (key 0x50: field 10, varint)
      0x58, 0x01,  // overlayType JOINT = 1 (key 0x58: field 11, varint)
      0x61, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // trackingPerformance 1.0 (key 0x61: field 12, fixed64)
};

// 2.7 monitoring: 227 bytes (framed)
const std::vector<std::uint8_t> kMon_2_7 = {
    0xdb, 0x00, 0x00, 0x00,  // L = 219, little-endian fixed32
    0x0a, 0x09,  // header: field 1, length-delimited, 9 bytes
      0x08, 0xc2, 0xa2, 0x91, 0x01,  // messageIdentifier 0x245142 = 2380098 (key 0x08: field 1, varint)
      0x10, 0x02,  // sequenceCounter = 2 (key 0x10: field 2, varint)
      0x18, 0x01,  // reflectedSequenceCounter = 1 (key 0x18: field 3, varint)
    0x12, 0x11,  // robotInfo: field 2, length-delimited, 17 bytes
      0x08, 0x07,  // numberOfJoints = 7 (key 0x08: field 1, varint)
      0x10, 0x00,  // safetyState = 0 (key 0x10: field 2, varint)
      0x2a, 0x07,  // driveState: field 5 packed, length-delimited, 7 bytes = one varint per joint
        0x02, 0x02, 0x02, 0x02, 0x02, 0x02, 0x02,  // driveState[0..6] = 2 each
      0x30, 0x02,  // operationMode = 2 (key 0x30: field 6, varint)
      0x38, 0x02,  // controlMode = 2 (key 0x38: field 7, varint)
    0x1a, 0xac, 0x01,  // monitorData: field 3, length-delimited, 172 bytes
      0x0a, 0x3a,  // measuredJointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x12, 0x3a,  // measuredTorque: field 2, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[0] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x32, 0x32,  // externalForce (2.7 only): Fx Fy Fz Tx Ty Tz: field 6, length-delimited, 50 bytes
        0x0a, 0x30,  // element: field 1 packed, length-delimited, 48 bytes = 6 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[0] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[1] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // element[2] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[3] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[4] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[5] 0
    0x22, 0x08,  // connectionInfo: field 4, length-delimited, 8 bytes
      0x08, 0x03,  // sessionState COMMANDING_WAIT = 3 (key 0x08: field 1, varint)
      0x10, 0x02,  // quality GOOD = 2 (key 0x10: field 2, varint)
      0x18, 0x01,  // sendPeriod (ms) = 1 (key 0x18: field 3, varint)
      0x20, 0x01,  // receiveMultiplier = 1 (key 0x20: field 4, varint)
    0x2a, 0x02,  // ipoData: field 5, length-delimited, 2 bytes
      0x50, 0x03,  // clientCommandMode TORQUE = 3 (key 0x50: field 10, varint)
    0x1d, 0x94, 0x8a, 0x48,  // CRC-32 0x488a941d of the 219 message bytes, little-endian fixed32
};

// 1.15 command: 146 bytes
const std::vector<std::uint8_t> kCmd_1_15 = {
    0x0a, 0x08,  // header: field 1, length-delimited, 8 bytes
      0x08, 0x81, 0x80, 0x0d,  // messageIdentifier 0x34001 = 212993 (key 0x08: field 1, varint)
      0x10, 0x02,  // sequenceCounter = 2 (key 0x10: field 2, varint)
      0x18, 0x01,  // reflectedSequenceCounter = 1 (key 0x18: field 3, varint)
    0x12, 0x85, 0x01,  // commandData: field 2, length-delimited, 133 bytes
      0x0a, 0x3a,  // jointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x1a, 0x3a,  // jointTorque: field 3, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[0] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0xbf,  // value[1] -1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x2a, 0x0b,  // writeIORequest[0]: field 5, length-delimited, 11 bytes
        0x0a, 0x02, 0x44, 0x4f,  // name "DO" (field 1, length 2)
        0x10, 0x01,  // type DIGITAL = 1 (key 0x10: field 2, varint)
        0x18, 0x01,  // direction OUTPUT = 1 (key 0x18: field 3, varint)
        0x20, 0xac, 0x02,  // digitalValue = 300 (key 0x20: field 4, varint)
};

// 2.5 command: 125 bytes
const std::vector<std::uint8_t> kCmd_2_5 = {
    0x0a, 0x09,  // header: field 1, length-delimited, 9 bytes
      0x08, 0x81, 0x80, 0x0d,  // messageIdentifier 0x34001 = 212993 (key 0x08: field 1, varint)
      0x10, 0x00,  // sequenceCounter = 0 (key 0x10: field 2, varint)
      0x18, 0xc8, 0x01,  // reflectedSequenceCounter = 200 (key 0x18: field 3, varint)
    0x12, 0x70,  // commandData: field 2, length-delimited, 112 bytes
      0x0a, 0x3a,  // jointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x12, 0x32,  // cartesianWrenchFeedForward: field 2, length-delimited, 50 bytes
        0x0a, 0x30,  // element: field 1 packed, length-delimited, 48 bytes = 6 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // element[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[1] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[2] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[3] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[4] 0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // element[5] 0
};

// 2.7 command: 140 bytes (framed)
const std::vector<std::uint8_t> kCmd_2_7 = {
    0x84, 0x00, 0x00, 0x00,  // L = 132, little-endian fixed32
    0x0a, 0x08,  // header: field 1, length-delimited, 8 bytes
      0x08, 0x81, 0x80, 0x0d,  // messageIdentifier 0x34001 = 212993 (key 0x08: field 1, varint)
      0x10, 0x03,  // sequenceCounter = 3 (key 0x10: field 2, varint)
      0x18, 0x02,  // reflectedSequenceCounter = 2 (key 0x18: field 3, varint)
    0x12, 0x78,  // commandData: field 2, length-delimited, 120 bytes
      0x0a, 0x3a,  // jointPosition: field 1, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // value[0] 1.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
      0x1a, 0x3a,  // jointTorque: field 3, length-delimited, 58 bytes
        0x0a, 0x38,  // value: field 1 packed, length-delimited, 56 bytes = 7 doubles
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[0] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[1] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[2] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[3] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[4] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[5] 0.0
          0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // value[6] 0.0
    0xee, 0x91, 0x85, 0x26,  // CRC-32 0x268591ee of the 132 message bytes, little-endian fixed32
};

JointArray unit(std::size_t i, double v) {
  JointArray a{};
  a[i] = v;
  return a;
}

RobotInfo robot_info(SafetyState s, DriveState d, OperationMode o, ControlMode c) {
  RobotInfo r;
  r.has_safety_state = r.has_operation_mode = r.has_control_mode = true;
  r.safety_state = s;
  r.drive_state_count = kNumJoints;
  r.drive_state.fill(d);
  r.operation_mode = o;
  r.control_mode = c;
  return r;
}

MonitoringData mon_1_15() {
  MonitoringData m;
  m.sequence = 1;
  m.reflected_sequence = 0;
  m.robot_info = robot_info(SafetyState::NormalOperation, DriveState::Active, OperationMode::AutomaticMode,
                            ControlMode::JointImpedance);
  m.measured_joint_position = unit(0, 1.0);
  m.measured_torque = unit(6, -1.0);
  m.has_commanded_joint_position = true;
  m.commanded_joint_position = unit(0, 1.0);
  m.io.add(IoValue::boolean("In1", IoDirection::Input, true));
  m.has_timestamp = true;
  m.timestamp_sec = 1;
  m.timestamp_nanosec = 5000;
  m.session_state = SessionState::MonitoringWait;
  m.quality = Quality::Poor;
  m.send_period_ms = 1;
  m.receive_multiplier = 1;
  m.client_command_mode = ClientCommandMode::Torque;
  return m;
}

MonitoringData mon_2_5() {
  MonitoringData m;
  m.sequence = 300;
  m.reflected_sequence = 7;
  m.robot_info = robot_info(SafetyState::SafetyStopLevel0, DriveState::Off, OperationMode::TestMode1, ControlMode::Position);
  m.measured_joint_position = unit(0, 1.0);
  m.io.add(IoValue::analog_value("AO", IoDirection::Output, 0.5));
  m.session_state = SessionState::CommandingActive;
  m.quality = Quality::Excellent;
  m.send_period_ms = 2;
  m.has_ipo_joint_position = true;
  m.ipo_joint_position = unit(0, 1.0);
  m.client_command_mode = ClientCommandMode::JointPosition;
  m.has_overlay_type = true;
  m.overlay_type = OverlayType::Joint;
  m.has_tracking_performance = true;
  m.tracking_performance = 1.0;
  return m;
}

MonitoringData mon_2_7() {
  MonitoringData m;
  m.sequence = 2;
  m.reflected_sequence = 1;
  m.robot_info = robot_info(SafetyState::NormalOperation, DriveState::Active, OperationMode::AutomaticMode,
                            ControlMode::JointImpedance);
  m.measured_joint_position = unit(0, 1.0);
  m.has_external_force = true;
  m.external_force = {0, 0, 1.0, 0, 0, 0};
  m.session_state = SessionState::CommandingWait;
  m.quality = Quality::Good;
  m.client_command_mode = ClientCommandMode::Torque;
  return m;
}

CommandData cmd_1_15() {
  CommandData c;
  c.sequence = 2;
  c.reflected_sequence = 1;
  c.has_joint_position = c.has_torque = true;
  c.joint_position = unit(0, 1.0);
  c.joint_torque = unit(1, -1.0);
  c.io.add(IoValue::digital_value("DO", IoDirection::Output, 300));
  return c;
}

CommandData cmd_2_5() {
  CommandData c;
  c.sequence = 0;
  c.reflected_sequence = 200;
  c.has_joint_position = c.has_wrench = true;
  c.joint_position = unit(0, 1.0);
  c.wrench = {1.0, 0, 0, 0, 0, 0};
  return c;
}

CommandData cmd_2_7() {
  CommandData c;
  c.sequence = 3;
  c.reflected_sequence = 2;
  c.has_joint_position = c.has_torque = true;
  c.joint_position = unit(0, 1.0);
  return c;
}

struct Golden {
  Version version;
  const std::vector<std::uint8_t>& mon_bytes;
  MonitoringData mon;
  const std::vector<std::uint8_t>& cmd_bytes;
  CommandData cmd;
};

std::vector<Golden> goldens() {
  return {{Version::V1_15, kMon_1_15, mon_1_15(), kCmd_1_15, cmd_1_15()},
          {Version::V2_5, kMon_2_5, mon_2_5(), kCmd_2_5, cmd_2_5()},
          {Version::V2_7, kMon_2_7, mon_2_7(), kCmd_2_7, cmd_2_7()}};
}

}  // namespace

TEST(FriGolden, EncoderWritesTheHandWrittenBytes) {
  for (const Golden& g : goldens()) {
    SCOPED_TRACE(to_string(g.version));
    std::vector<std::uint8_t> buf(kMaxDatagramSize);
    std::size_t len = 0;
    ASSERT_EQ(encode_monitoring(g.version, g.mon, buf, len), EncodeStatus::Ok);
    EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(len)), g.mon_bytes);
    ASSERT_EQ(encode_command(g.version, g.cmd, buf, len), EncodeStatus::Ok);
    EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(len)), g.cmd_bytes);
  }
}

TEST(FriGolden, DecoderReadsTheHandWrittenBytes) {
  for (const Golden& g : goldens()) {
    SCOPED_TRACE(to_string(g.version));
    MonitoringData m;
    ASSERT_EQ(decode_monitoring(g.version, g.mon_bytes, m), DecodeStatus::Ok);
    fri_test::expect_equal(g.mon, m);
    CommandData c;
    ASSERT_EQ(decode_command(g.version, g.cmd_bytes, c), DecodeStatus::Ok);
    fri_test::expect_equal(g.cmd, c);
  }
}

// Each golden in the wrong version: the framing tells 2.7 from the bare versions; 1.15 and 2.5
// read each other's bare messages, skipping (never misreading) the other's fields by tag.
TEST(FriGolden, WrongVersionIsRefusedOrSkippedByTag) {
  MonitoringData m;
  CommandData c;
  EXPECT_EQ(decode_monitoring(Version::V2_7, kMon_1_15, m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V2_7, kMon_2_5, m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_command(Version::V2_7, kCmd_1_15, c), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V1_15, kMon_2_7, m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_monitoring(Version::V2_5, kMon_2_7, m), DecodeStatus::WrongFraming);
  EXPECT_EQ(decode_command(Version::V1_15, kCmd_2_7, c), DecodeStatus::WrongFraming);
  ASSERT_EQ(decode_monitoring(Version::V2_5, kMon_1_15, m), DecodeStatus::Ok);
  EXPECT_FALSE(m.has_commanded_joint_position);  // tag 3 is not in 2.5's layout
  EXPECT_EQ(m.measured_torque, unit(6, -1.0));
  // 2.5 ipo data in 1.15: JOINT_POSITION is 1.15's POSITION, the same value.
  ASSERT_EQ(decode_monitoring(Version::V1_15, kMon_2_5, m), DecodeStatus::Ok);
  EXPECT_EQ(m.client_command_mode, ClientCommandMode::JointPosition);
}

TEST(FriGolden, SizesAreTheLayoutsSums) {
  // header 11 + robotInfo 19 + monitorData 3 + 200 + connectionInfo 10 + ipoData 4
  EXPECT_EQ(kMon_1_15.size(), 247u);
  // 2.7: 8 framing bytes around the message
  EXPECT_EQ(kMon_2_7.size(), 8u + (static_cast<std::size_t>(kMon_2_7[0]) | static_cast<std::size_t>(kMon_2_7[1]) << 8));
  EXPECT_EQ(kCmd_2_7.size(), 8u + kCmd_2_7[0]);
}

namespace {

using fri_test::Wire;

// The pieces of a message as KUKA's own encoders write them: repeated scalars unpacked, one key per
// value (wire.hpp).
Wire kuka_joint_values(const JointArray& a) {
  Wire w;
  for (double x : a) w.dbl(fri_test::tag::kJvValue, x);
  return w;
}

Wire kuka_robot_info(int safety, int drive, int op, int control) {
  using namespace fri_test::tag;
  Wire ri;
  ri.varint(kRiNumberOfJoints, 7).enumv(kRiSafetyState, safety);
  for (int i = 0; i < 7; ++i) ri.enumv(kRiDriveState, drive);
  ri.enumv(kRiOperationMode, op).enumv(kRiControlMode, control);
  return ri;
}

Wire kuka_connection_info(int state, int quality, int period) {
  using namespace fri_test::tag;
  Wire c;
  c.enumv(kCiSessionState, state).enumv(kCiQuality, quality).varint(kCiSendPeriod, period).varint(kCiReceiveMultiplier, 1);
  return c;
}

}  // namespace

// The same messages as KUKA's own encoders write them (repeated scalars unpacked, one key per
// value; wire.hpp) decode to the same structs: 1.15 and 2.7 (framed) monitoring, 1.15 and 2.7
// commands.
TEST(FriGolden, KukaStyleUnpackedMonitoring115DecodesTheSame) {
  using namespace fri_test::tag;
  const MonitoringData g = mon_1_15();
  Wire md, io, ts, ipo, m;
  io.str(kIoName, "In1").enumv(kIoType, 0).enumv(kIoDirection, 0).varint(kIoDigitalValue, 1);
  ts.varint(kTsSec, 1).varint(kTsNanosec, 5000);
  md.sub(kMdMeasuredJointPosition, kuka_joint_values(g.measured_joint_position))
      .sub(kMdMeasuredTorque, kuka_joint_values(g.measured_torque))
      .sub(kMdCommandedJointPosition, kuka_joint_values(g.commanded_joint_position)).sub(kMdReadIORequest, io)
      .sub(kMdTimestamp, ts);
  ipo.enumv(kIpoClientCommandMode, 3);
  m.sub(kMonHeader, fri_test::header(fri_test::kMonitoringMessageId, 1, 0)).sub(kMonRobotInfo, kuka_robot_info(0, 2, 2, 2))
      .sub(kMonMonitorData, md).sub(kMonConnectionInfo, kuka_connection_info(1, 0, 1)).sub(kMonIpoData, ipo);
  MonitoringData got;
  ASSERT_EQ(decode_monitoring(Version::V1_15, m.b, got), DecodeStatus::Ok);
  fri_test::expect_equal(g, got);
}

TEST(FriGolden, KukaStyleUnpackedMonitoring27DecodesTheSame) {
  using namespace fri_test::tag;
  const MonitoringData g = mon_2_7();
  Wire md, force, ipo, m;
  for (double x : g.external_force) force.dbl(kCvElement, x);
  md.sub(kMdMeasuredJointPosition, kuka_joint_values(g.measured_joint_position))
      .sub(kMdMeasuredTorque, kuka_joint_values(g.measured_torque)).sub(kMdExternalForce, force);
  ipo.enumv(kIpoClientCommandMode, 3);
  m.sub(kMonHeader, fri_test::header(fri_test::kMonitoringMessageId, 2, 1)).sub(kMonRobotInfo, kuka_robot_info(0, 2, 2, 2))
      .sub(kMonMonitorData, md).sub(kMonConnectionInfo, kuka_connection_info(3, 2, 1)).sub(kMonIpoData, ipo);
  MonitoringData got;
  ASSERT_EQ(decode_monitoring(Version::V2_7, fri_test::framed(m.b), got), DecodeStatus::Ok);
  fri_test::expect_equal(g, got);
}

TEST(FriGolden, KukaStyleUnpackedCommand115DecodesTheSame) {
  using namespace fri_test::tag;
  const CommandData g = cmd_1_15();
  Wire cd, io, m;
  io.str(kIoName, "DO").enumv(kIoType, 1).enumv(kIoDirection, 1).varint(kIoDigitalValue, 300);
  cd.sub(kCdJointPosition, kuka_joint_values(g.joint_position)).sub(kCdJointTorque, kuka_joint_values(g.joint_torque))
      .sub(kCdWriteIORequest, io);
  m.sub(kCmdHeader, fri_test::header(fri_test::kCommandMessageId, 2, 1)).sub(kCmdCommandData, cd);
  CommandData got;
  ASSERT_EQ(decode_command(Version::V1_15, m.b, got), DecodeStatus::Ok);
  fri_test::expect_equal(g, got);
}

TEST(FriGolden, KukaStyleUnpackedCommand27DecodesTheSame) {
  using namespace fri_test::tag;
  const CommandData g = cmd_2_7();
  Wire cd, m;
  cd.sub(kCdJointPosition, kuka_joint_values(g.joint_position)).sub(kCdJointTorque, kuka_joint_values(g.joint_torque));
  m.sub(kCmdHeader, fri_test::header(fri_test::kCommandMessageId, 3, 2)).sub(kCmdCommandData, cd);
  CommandData got;
  ASSERT_EQ(decode_command(Version::V2_7, fri_test::framed(m.b), got), DecodeStatus::Ok);
  fri_test::expect_equal(g, got);
}
