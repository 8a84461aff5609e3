// A fastddsgen type to and from its CDR bytes as DDS sends them and rosbag2 stores them
// (4-byte encapsulation header, then XCDR1 little endian), without DDS entities.
#pragma once

#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace roadwork::dds {

template <class PubSub, class Ros>
bool encode_cdr(const Ros& m, std::vector<std::uint8_t>* out) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<Ros*>(&m))());
  if (!type.serialize(const_cast<Ros*>(&m), &payload)) return false;
  out->assign(payload.data, payload.data + payload.length);
  return true;
}

// A sequence's length is checked against the bytes left before anything is allocated: a
// malformed message is refused, never a huge allocation (see the fuzz and bad-input tests).
template <class PubSub, class Ros>
bool decode_cdr(const std::uint8_t* data, size_t size, Ros* m, std::string* why) {
  if (size < 4) {
    *why = "CDR payload of " + std::to_string(size) + " bytes, shorter than its header";
    return false;
  }
  if (size > 0xFFFFFFF0u) {
    *why = "CDR payload too large";
    return false;
  }
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  bool ok = false;
  try {
    ok = type.deserialize(&payload, m);
  } catch (const std::exception& e) {
    *why = std::string("malformed CDR: ") + e.what();
    return false;
  }
  if (!ok) *why = "malformed CDR (the data ends before the message does)";
  return ok;
}

}  // namespace roadwork::dds
