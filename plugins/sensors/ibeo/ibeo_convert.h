// Between the Ibeo protocol's types (ibeo_protocol.h) and the SDK's messages: NTP time stamps and
// nanosecond timestamps, ECU object lists and LIDAR_OBJECTS, LUX scans and POINT_CLOUD. No node
// types here, so unit tests and the benchmark call it directly.
//
// Frames: the ECU reports objects in its vehicle coordinate system (origin on the ground under the
// rear axle, x forward, y left), which is the SDK's vehicle frame, so objects pass unchanged. A LUX
// scan is in the scanner's own frame and is moved into the vehicle frame by the scanner's mount.
#pragma once

#include <cstdint>
#include <string>

#include <roadwork/messages.h>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

// NTP 32.32 <-> unix nanoseconds, each to the nearest value the other can hold. NTP's step is
// 0.23 ns, finer than a nanosecond, so ns -> NTP -> ns gives back the same nanosecond for every
// time NTP can hold (1900 to 2036); outside that range the NTP value is clamped.
std::int64_t unix_ns_of(NtpTime t);
NtpTime ntp_of_unix_ns(std::int64_t unix_ns);

// Object list -> LIDAR_OBJECTS: ids, age, class, flags, box centre (as `reference`, the SDK's
// reference point), size and yaw, absolute velocity, contour points in order. False with `why`
// naming the object and field when a value is not finite.
bool to_lidar_objects(const ObjectList& list, LidarObjects* out, std::string* why);

// What the 0x2280 wire could not hold when writing a LIDAR_OBJECTS packet: the encoder keeps the
// low 16 bits of an id, writes at most 255 contour points, and a class above 255 as 0.
struct WireLoss {
  std::uint64_t wide_ids = 0, cut_contours = 0, wide_classes = 0;
};

// LIDAR_OBJECTS -> object list for encode_objects_ecu_et, stamped `scan_start`. False with `why`
// for a non-finite value or one outside the float range of the wire. `loss` (optional) counts what
// the wire will narrow.
bool to_object_list(const LidarObjects& in, NtpTime scan_start, ObjectList* out, std::string* why,
                    WireLoss* loss = nullptr);

// A scanner's mount in the vehicle frame: position (m) and rotation, applied as yaw about z, then
// pitch about y, then roll about x (right-handed: yaw left-positive, pitch nose-down-positive, roll
// right-side-down-positive), i.e. vehicle = position + Rz(yaw) Ry(pitch) Rx(roll) sensor.
struct Mount {
  double x = 0, y = 0, z = 0;
  double yaw = 0, pitch = 0, roll = 0;  // rad
};
// The mount a LUX reports in its scan header (when it was configured with one).
Mount mount_of(const Scan& scan);

struct CloudOptions {
  Mount mount;
  std::uint8_t drop_flags = 0;  // points with any of these ScanPoint flags are left out
};

// LUX scan -> POINT_CLOUD in the vehicle frame: ring = layer (4 rings), intensity = echo pulse
// width over kFullEchoWidth (clamped to 1), time = seconds after the scan's start, interpolated
// along the sweep from the start angle to the end angle. False with `why` for a non-finite mount
// or point.
constexpr double kFullEchoWidth = 2.0;  // m; wider echoes are rare on road surfaces and objects
bool to_point_cloud(const Scan& scan, const CloudOptions& options, PointCloud* out, std::string* why);

}  // namespace roadwork::ibeo
