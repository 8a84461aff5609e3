// Timestamped, immutable, type-tagged packets.
//
// A packet holds a shared_ptr<const T>, so fan-out to many consumers costs one reference count.
// Types are identified by the message's kType string (e.g. "IMAGE"), not by RTTI, so a packet made
// in one plugin library can be read in another.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string_view>
#include <utility>

namespace roadwork {

// Sensor time in nanoseconds. For simulated drives, time since the start of the drive.
using Timestamp = std::int64_t;

constexpr Timestamp kNanosPerSecond = 1'000'000'000;
inline constexpr double to_seconds(Timestamp t) { return static_cast<double>(t) * 1e-9; }
inline constexpr Timestamp from_seconds(double s) {
  return static_cast<Timestamp>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

// Port type accepted by ports that take any packet (recorders, transports, test sinks).
inline constexpr const char* kAnyType = "ANY";

class Packet {
 public:
  Packet() = default;

  template <class T>
  Packet(Timestamp t, std::shared_ptr<const T> value)
      : timestamp_(t), type_(T::kType), data_(std::move(value)) {}

  template <class T>
  static Packet make(Timestamp t, T value) {
    return Packet(t, std::shared_ptr<const T>(std::make_shared<const T>(std::move(value))));
  }

  bool empty() const { return data_ == nullptr; }
  Timestamp timestamp() const { return timestamp_; }
  std::string_view type() const { return type_ ? std::string_view(type_) : std::string_view(); }

  template <class T>
  bool is() const {
    return data_ && type_ && std::strcmp(type_, T::kType) == 0;
  }

  // nullptr when empty or of another type.
  template <class T>
  const T* get() const {
    return is<T>() ? static_cast<const T*>(data_.get()) : nullptr;
  }

  template <class T>
  std::shared_ptr<const T> share() const {
    return is<T>() ? std::static_pointer_cast<const T>(data_) : nullptr;
  }

  // Same payload, another timestamp (used by nodes that re-stamp, e.g. rate limiters).
  Packet at(Timestamp t) const {
    Packet p = *this;
    p.timestamp_ = t;
    return p;
  }

  const std::shared_ptr<const void>& data() const { return data_; }

 private:
  Timestamp timestamp_ = 0;
  const char* type_ = nullptr;  // static storage of the message type; libraries are never unloaded
  std::shared_ptr<const void> data_;
};

}  // namespace roadwork
