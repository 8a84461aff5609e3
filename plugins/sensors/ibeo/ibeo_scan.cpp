// LUX scan decoder (0x2202): little-endian scan header, then 10-byte points in polar form that are
// converted to Cartesian sensor coordinates here.
#include <cmath>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCentimetre = 0.01;
constexpr double kLayerSpacing = 0.8 * kPi / 180.0;
constexpr std::uint8_t kLuxLayers = 4;
constexpr std::size_t kScanHeaderSize = 44;
constexpr std::size_t kScanPointSize = 10;

}  // namespace

double lux_layer_elevation(std::uint8_t layer) {
  // Layer 0 is the lowest beam; the fan is centred on the horizontal plane.
  return (double(layer) - 0.5 * (kLuxLayers - 1)) * kLayerSpacing;
}

Result<Scan> decode_scan_lux(const std::uint8_t* payload, std::size_t size) {
  ByteReader r(payload, size, ByteOrder::kLittle);
  Scan scan;
  scan.scan_number = r.u16("scan number");
  scan.scanner_status = r.u16("scanner status");
  r.skip(2, "sync phase offset");
  scan.start.raw = r.u64("scan start time");
  const std::size_t end_offset = r.offset();
  scan.end.raw = r.u64("scan end time");
  const std::size_t ticks_offset = r.offset();
  scan.angle_ticks_per_rotation = r.u16("angle ticks per rotation");
  const std::int16_t start_ticks = r.i16("start angle");
  const std::int16_t end_ticks = r.i16("end angle");
  const std::size_t count_offset = r.offset();
  const std::size_t count = r.u16("number of scan points");
  const std::int16_t yaw_ticks = r.i16("mounting yaw");
  const std::int16_t pitch_ticks = r.i16("mounting pitch");
  const std::int16_t roll_ticks = r.i16("mounting roll");
  scan.mounting_x = r.i16("mounting x") * kCentimetre;
  scan.mounting_y = r.i16("mounting y") * kCentimetre;
  scan.mounting_z = r.i16("mounting z") * kCentimetre;
  scan.flags = r.u16("flags");
  if (!r.ok()) return failure<Scan>(r.error());

  if (scan.angle_ticks_per_rotation == 0) {
    return failure<Scan>({"expected a non-zero number of angle ticks per rotation at offset " +
                              std::to_string(ticks_offset) + ", got 0",
                          ticks_offset});
  }
  if (scan.end.raw < scan.start.raw) {
    return failure<Scan>({"expected the scan end time at offset " + std::to_string(end_offset) +
                              " not to be before the scan start time",
                          end_offset});
  }
  const double rad_per_tick = 2.0 * kPi / scan.angle_ticks_per_rotation;
  scan.start_angle = start_ticks * rad_per_tick;
  scan.end_angle = end_ticks * rad_per_tick;
  scan.mounting_yaw = yaw_ticks * rad_per_tick;
  scan.mounting_pitch = pitch_ticks * rad_per_tick;
  scan.mounting_roll = roll_ticks * rad_per_tick;

  if (count > r.remaining() / kScanPointSize) {
    return failure<Scan>({"point count " + std::to_string(count) + " at offset " + std::to_string(count_offset) +
                              " needs " + std::to_string(count * kScanPointSize) + " bytes, but only " +
                              std::to_string(r.remaining()) + " bytes follow the " +
                              std::to_string(kScanHeaderSize) + "-byte scan header",
                          count_offset});
  }
  scan.points.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    r.set_item("point", i);
    ScanPoint& p = scan.points[i];
    const std::size_t layer_offset = r.offset();
    const std::uint8_t layer_and_echo = r.u8("layer and echo");
    p.layer = layer_and_echo & 0x0F;
    p.echo = layer_and_echo >> 4;
    p.flags = r.u8("point flags");
    const std::int16_t angle_ticks = r.i16("horizontal angle");
    p.distance = r.u16("radial distance") * kCentimetre;
    p.echo_width = r.u16("echo pulse width") * kCentimetre;
    r.skip(2, "reserved");
    if (!r.ok()) return failure<Scan>(r.error());
    if (p.layer >= kLuxLayers) {
      r.fail("expected a layer from 0 to 3 at offset " + std::to_string(layer_offset) + ", got " +
                 std::to_string(p.layer),
             layer_offset);
      return failure<Scan>(r.error());
    }
    p.horizontal_angle = angle_ticks * rad_per_tick;
    const double elevation = lux_layer_elevation(p.layer);
    const double ground_range = p.distance * std::cos(elevation);
    p.x = ground_range * std::cos(p.horizontal_angle);
    p.y = ground_range * std::sin(p.horizontal_angle);
    p.z = p.distance * std::sin(elevation);
  }
  r.clear_item();
  if (r.remaining() != 0) {
    return failure<Scan>({"expected the payload to end at offset " + std::to_string(r.offset()) + " after " +
                              std::to_string(count) + " points, but it is " + std::to_string(size) +
                              " bytes long",
                          r.offset()});
  }
  return success(std::move(scan));
}

}  // namespace roadwork::ibeo
