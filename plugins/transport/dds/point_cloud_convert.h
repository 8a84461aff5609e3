// sensor_msgs/PointCloud2 <-> POINT_CLOUD. Outgoing clouds use the SDK's own layout (x, y, z,
// intensity FLOAT32, ring UINT16, time FLOAT32; 24 bytes a point), so writing is one copy.
// Incoming clouds are read field by field, by name: x, y, z are required (FLOAT32 or FLOAT64);
// intensity, ring and time (or t, time_offset) are taken when present in any numeric type, as
// drivers differ; NaN points (dense = false) are dropped and counted.
#pragma once

#include <cstddef>
#include <string>

#include <roadwork/messages.h>

#include "sensor_msgs/msg/PointCloud2.h"

namespace roadwork::dds {

bool from_ros(const sensor_msgs::msg::dds_::PointCloud2_& m, PointCloud* out, Timestamp* stamp, std::string* why,
              std::size_t* dropped_nonfinite = nullptr);
sensor_msgs::msg::dds_::PointCloud2_ to_ros(const PointCloud& c, Timestamp stamp, const std::string& frame_id);

}  // namespace roadwork::dds
