#include "ros2_convert.h"

#include <cmath>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <roadwork/geo.h>

namespace roadwork::dds {

bool from_ros_time(const builtin_interfaces::msg::dds_::Time_& t, Timestamp* out, std::string* why) {
  if (t.sec() < 0) {
    *why = "header.stamp.sec is negative (" + std::to_string(t.sec()) + ")";
    return false;
  }
  if (t.nanosec() >= 1000000000u) {
    *why = "header.stamp.nanosec is " + std::to_string(t.nanosec()) + ", not below 1e9";
    return false;
  }
  *out = static_cast<Timestamp>(t.sec()) * 1000000000LL + static_cast<Timestamp>(t.nanosec());
  return true;
}

builtin_interfaces::msg::dds_::Time_ to_ros_time(Timestamp t) {
  builtin_interfaces::msg::dds_::Time_ out;
  out.sec(static_cast<std::int32_t>(t / 1000000000LL));
  out.nanosec(static_cast<std::uint32_t>(t % 1000000000LL));
  return out;
}

bool from_ros(const nav_msgs::msg::dds_::Odometry_& m, Odometry* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  const auto& p = m.pose().pose().position();
  const auto& q = m.pose().pose().orientation();
  const auto& v = m.twist().twist().linear();
  const auto& w = m.twist().twist().angular();
  for (double x : {p.x(), p.y(), q.x(), q.y(), q.z(), q.w(), v.x(), w.z()})
    if (!std::isfinite(x)) {
      *why = "a non-finite number in the pose or twist";
      return false;
    }
  const double n2 = q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w();
  if (n2 < 1e-12) {
    *why = "pose.pose.orientation is the zero quaternion";
    return false;
  }
  out->pose.x = p.x();
  out->pose.y = p.y();
  // Yaw of the quaternion (rotation about z), in a form that needs no normalization.
  out->pose.yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                             q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z());
  out->speed = v.x();
  out->yaw_rate = w.z();
  return true;
}

nav_msgs::msg::dds_::Odometry_ to_ros(const Odometry& o, Timestamp stamp, const std::string& frame_id,
                                      const std::string& child_frame_id) {
  nav_msgs::msg::dds_::Odometry_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.child_frame_id(child_frame_id);
  m.pose().pose().position().x(o.pose.x);
  m.pose().pose().position().y(o.pose.y);
  m.pose().pose().position().z(0.0);
  m.pose().pose().orientation().x(0.0);
  m.pose().pose().orientation().y(0.0);
  m.pose().pose().orientation().z(std::sin(0.5 * o.pose.yaw));
  m.pose().pose().orientation().w(std::cos(0.5 * o.pose.yaw));
  m.twist().twist().linear().x(o.speed);
  m.twist().twist().angular().z(o.yaw_rate);
  return m;
}

bool from_ros(const sensor_msgs::msg::dds_::NavSatFix_& m, GnssFix* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  if (m.status().status() < 0) {
    *why = "no fix (status " + std::to_string(static_cast<int>(m.status().status())) + ")";
    return false;
  }
  if (!std::isfinite(m.latitude()) || !std::isfinite(m.longitude()) || std::abs(m.latitude()) > 90.0 ||
      std::abs(m.longitude()) > 180.0) {
    *why = "latitude/longitude out of range";
    return false;
  }
  out->latitude = m.latitude();
  out->longitude = m.longitude();
  out->altitude = std::isfinite(m.altitude()) ? m.altitude() : 0.0;
  const auto& c = m.position_covariance();
  const double var = 0.5 * (c[0] + c[4]);
  out->horizontal_sigma = m.position_covariance_type() >= 1 && std::isfinite(var) && var > 0 ? std::sqrt(var) : 0.0;
  return true;
}

sensor_msgs::msg::dds_::NavSatFix_ to_ros(const GnssFix& g, Timestamp stamp, const std::string& frame_id) {
  sensor_msgs::msg::dds_::NavSatFix_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.status().status(0);
  m.status().service(1);
  m.latitude(g.latitude);
  m.longitude(g.longitude);
  m.altitude(g.altitude);
  std::array<double, 9> c{};
  c[0] = c[4] = g.horizontal_sigma * g.horizontal_sigma;
  m.position_covariance(c);
  m.position_covariance_type(g.horizontal_sigma > 0 ? 2 : 0);
  return m;
}

}  // namespace roadwork::dds

// ------------------------------------------------------------------------------------ images

namespace roadwork::dds {

namespace {

int channels_of(const std::string& encoding) {
  if (encoding == "bgr8" || encoding == "rgb8") return 3;
  if (encoding == "mono8") return 1;
  return 0;
}

}  // namespace

namespace {

// The checks of an Image message; the bytes of step x height it holds, or 0 with the reason.
std::uint64_t check_image(const sensor_msgs::msg::dds_::Image_& m, std::string* why);

}  // namespace

bool from_ros_taking(sensor_msgs::msg::dds_::Image_& m, Image* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  const std::uint64_t need = check_image(m, why);
  if (need == 0) return false;
  out->width = static_cast<int>(m.width());
  out->height = static_cast<int>(m.height());
  out->encoding = m.encoding();
  out->step = static_cast<int>(m.step());
  out->data.swap(m.data());
  out->data.resize(static_cast<size_t>(need));
  out->frame_id = m.header().frame_id();
  return true;
}

namespace {

std::uint64_t check_image(const sensor_msgs::msg::dds_::Image_& m, std::string* why) {
  const int ch = channels_of(m.encoding());
  if (ch == 0) {
    *why = "encoding '" + m.encoding() + "' is not one of bgr8, rgb8, mono8";
    return 0;
  }
  if (m.width() == 0 || m.height() == 0 || m.width() > 65535 || m.height() > 65535) {
    *why = "image size " + std::to_string(m.width()) + "x" + std::to_string(m.height()) + " out of range";
    return 0;
  }
  const std::uint64_t row = static_cast<std::uint64_t>(m.width()) * static_cast<std::uint64_t>(ch);
  if (m.step() < row) {
    *why = "step " + std::to_string(m.step()) + " is less than width x channels (" + std::to_string(row) + ")";
    return 0;
  }
  const std::uint64_t need = static_cast<std::uint64_t>(m.step()) * m.height();
  if (m.data().size() < need) {
    *why = "data has " + std::to_string(m.data().size()) + " bytes, step x height is " + std::to_string(need);
    return 0;
  }
  return need;
}

}  // namespace

bool from_ros(const sensor_msgs::msg::dds_::Image_& m, Image* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  const std::uint64_t need = check_image(m, why);
  if (need == 0) return false;
  out->width = static_cast<int>(m.width());
  out->height = static_cast<int>(m.height());
  out->encoding = m.encoding();
  out->step = static_cast<int>(m.step());
  out->data.assign(m.data().begin(), m.data().begin() + static_cast<long>(need));
  out->frame_id = m.header().frame_id();
  return true;
}

sensor_msgs::msg::dds_::Image_ to_ros(const Image& im, Timestamp stamp) {
  sensor_msgs::msg::dds_::Image_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(im.frame_id);
  m.height(static_cast<std::uint32_t>(im.height));
  m.width(static_cast<std::uint32_t>(im.width));
  m.encoding(im.encoding);
  m.is_bigendian(0);
  m.step(static_cast<std::uint32_t>(im.step));
  m.data(im.data);
  return m;
}

// ------------------------------------------------------------------------------------ camera info

bool from_ros(const sensor_msgs::msg::dds_::CameraInfo_& m, const CameraInfo& mount, CameraInfo* out,
              Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  const auto& k = m.k();
  if (!(k[0] > 0) || !(k[4] > 0) || !std::isfinite(k[2]) || !std::isfinite(k[5])) {
    *why = "K has no positive focal lengths";
    return false;
  }
  const std::string& model = m.distortion_model();
  if (!m.d().empty() && model != "plumb_bob" && model != "rational_polynomial") {
    *why = "distortion_model '" + model + "' (expected plumb_bob)";
    return false;
  }
  *out = mount;
  out->width = static_cast<int>(m.width());
  out->height = static_cast<int>(m.height());
  out->fx = k[0];
  out->fy = k[4];
  out->cx = k[2];
  out->cy = k[5];
  out->distortion = {{0, 0, 0, 0, 0}};
  for (size_t i = 0; i < 5 && i < m.d().size(); ++i) out->distortion[i] = m.d()[i];
  return true;
}

sensor_msgs::msg::dds_::CameraInfo_ to_ros(const CameraInfo& c, Timestamp stamp, const std::string& frame_id) {
  sensor_msgs::msg::dds_::CameraInfo_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  m.height(static_cast<std::uint32_t>(c.height));
  m.width(static_cast<std::uint32_t>(c.width));
  m.distortion_model("plumb_bob");
  m.d(std::vector<double>(c.distortion.begin(), c.distortion.end()));
  m.k({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1});
  m.r({1, 0, 0, 0, 1, 0, 0, 0, 1});
  m.p({c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0});
  return m;
}

// ------------------------------------------------------------------------------------ project types

namespace {

using P2 = roadwork_msgs::msg::dds_::Point2_;

P2 point(const Vec2& v) {
  P2 p;
  p.x(v.x());
  p.y(v.y());
  return p;
}
Vec2 vec(const P2& p) { return Vec2(p.x(), p.y()); }

std::vector<P2> points(const Polyline& line) {
  std::vector<P2> out;
  out.reserve(line.size());
  for (const Vec2& v : line) out.push_back(point(v));
  return out;
}

bool finite_points(const std::vector<P2>& pts) {
  for (const P2& p : pts)
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  return true;
}

// A box as the x0 y0 x1 y1 fields of a roadwork_msgs Detection or TruthBox.
template <class R>
void put_box(R& r, const Box& b) {
  r.x0(b.x0);
  r.y0(b.y0);
  r.x1(b.x1);
  r.y1(b.y1);
}
template <class R>
Box box_of(const R& r) {
  return Box{r.x0(), r.y0(), r.x1(), r.y1()};
}

Polyline polyline(const std::vector<P2>& pts) {
  Polyline out;
  out.reserve(pts.size());
  for (const P2& p : pts) out.push_back(vec(p));
  return out;
}

}  // namespace

bool from_ros(const roadwork_msgs::msg::dds_::GeoOrigin_& m, GeoOrigin* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  if (!std::isfinite(m.latitude()) || !std::isfinite(m.longitude()) || std::abs(m.latitude()) > 90.0 ||
      std::abs(m.longitude()) > 180.0) {
    *why = "latitude/longitude out of range";
    return false;
  }
  out->latitude = m.latitude();
  out->longitude = m.longitude();
  out->altitude = std::isfinite(m.altitude()) ? m.altitude() : 0.0;
  return true;
}

roadwork_msgs::msg::dds_::GeoOrigin_ to_ros(const GeoOrigin& g, Timestamp stamp) {
  roadwork_msgs::msg::dds_::GeoOrigin_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id("map");
  m.latitude(g.latitude);
  m.longitude(g.longitude);
  m.altitude(g.altitude);
  return m;
}

bool from_ros(const roadwork_msgs::msg::dds_::LidarObjects_& m, LidarObjects* out, Timestamp* stamp,
              std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  out->frame_id = m.header().frame_id();
  out->scan_number = m.scan_number();
  out->objects.clear();
  out->objects.reserve(m.objects().size());
  for (size_t i = 0; i < m.objects().size(); ++i) {
    const auto& o = m.objects()[i];
    if (!finite_points(o.contour()) || !finite_points({o.reference(), o.velocity(), o.size()}) ||
        !std::isfinite(o.yaw()) || !std::isfinite(o.height()) || o.height() < 0) {
      *why = "object " + std::to_string(i) + " (id " + std::to_string(o.id()) + ") has a non-finite number or a negative height";
      return false;
    }
    LidarObject lo;
    lo.id = o.id();
    lo.contour = polyline(o.contour());
    lo.reference = vec(o.reference());
    lo.velocity = vec(o.velocity());
    lo.size = vec(o.size());
    lo.yaw = o.yaw();
    lo.classification = o.classification();
    lo.flags = o.flags();
    lo.age = o.age();
    lo.height = o.height();
    out->objects.push_back(std::move(lo));
  }
  return true;
}

roadwork_msgs::msg::dds_::LidarObjects_ to_ros(const LidarObjects& o, Timestamp stamp) {
  roadwork_msgs::msg::dds_::LidarObjects_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(o.frame_id);
  m.scan_number(o.scan_number);
  m.objects().reserve(o.objects.size());
  for (const LidarObject& lo : o.objects) {
    roadwork_msgs::msg::dds_::LidarObject_ r;
    r.id(lo.id);
    r.contour(points(lo.contour));
    r.reference(point(lo.reference));
    r.velocity(point(lo.velocity));
    r.size(point(lo.size));
    r.yaw(lo.yaw);
    r.classification(lo.classification);
    r.flags(lo.flags);
    r.age(lo.age);
    r.height(lo.height);
    m.objects().push_back(std::move(r));
  }
  return m;
}

bool from_ros(const roadwork_msgs::msg::dds_::Detections_& m, Detections* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  if (!from_ros_time(m.image_stamp(), &out->image_stamp, why)) {
    *why = "image_stamp: " + *why;
    return false;
  }
  out->image_width = static_cast<int>(m.image_width());
  out->image_height = static_cast<int>(m.image_height());
  out->items.clear();
  for (size_t i = 0; i < m.items().size(); ++i) {
    const auto& d = m.items()[i];
    if (!std::isfinite(d.x0()) || !std::isfinite(d.y0()) || !std::isfinite(d.x1()) || !std::isfinite(d.y1()) ||
        !std::isfinite(d.score())) {
      *why = "detection " + std::to_string(i) + " has a non-finite number";
      return false;
    }
    Detection det;
    det.class_id = d.class_id();
    det.label = d.label();
    det.score = d.score();
    det.box = box_of(d);
    out->items.push_back(std::move(det));
  }
  return true;
}

roadwork_msgs::msg::dds_::Detections_ to_ros(const Detections& d, Timestamp stamp) {
  roadwork_msgs::msg::dds_::Detections_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id("camera");
  m.image_stamp(to_ros_time(d.image_stamp));
  m.image_width(static_cast<std::uint32_t>(d.image_width));
  m.image_height(static_cast<std::uint32_t>(d.image_height));
  for (const Detection& det : d.items) {
    roadwork_msgs::msg::dds_::Detection_ r;
    r.class_id(det.class_id);
    r.label(det.label);
    r.score(det.score);
    put_box(r, det.box);
    m.items().push_back(std::move(r));
  }
  return m;
}

bool from_ros(const roadwork_msgs::msg::dds_::Roadworks_& m, Roadworks* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  out->vehicle_pose = Pose2{m.vehicle_x(), m.vehicle_y(), m.vehicle_yaw()};
  out->sites.clear();
  for (size_t i = 0; i < m.sites().size(); ++i) {
    const auto& s = m.sites()[i];
    if (!finite_points(s.outline_world()) || !finite_points(s.hull_world())) {
      *why = "site " + std::to_string(i) + " has a non-finite point";
      return false;
    }
    Roadwork r;
    r.id = s.id();
    for (const auto& o : s.objects()) {
      RoadworkObject ro;
      ro.lidar_id = o.lidar_id();
      ro.class_id = o.class_id();
      ro.points_world = polyline(o.points_world());
      ro.ghost = o.ghost();
      std::string ignored;
      from_ros_time(o.last_seen(), &ro.last_seen, &ignored);
      r.objects.push_back(std::move(ro));
    }
    r.outline_world = polyline(s.outline_world());
    r.hull_world = polyline(s.hull_world());
    r.length_m = s.length_m();
    r.depth_m = s.depth_m();
    r.start_world = vec(s.start_world());
    r.end_world = vec(s.end_world());
    r.far_corner_world = vec(s.far_corner_world());
    if (!from_ros_time(s.first_seen(), &r.first_seen, why) || !from_ros_time(s.last_seen(), &r.last_seen, why)) {
      *why = "site " + std::to_string(i) + ": " + *why;
      return false;
    }
    for (int c = 0; c < kNumClasses && c < 4; ++c) r.class_counts[c] = s.class_counts()[c];
    r.finished = s.finished();
    r.close_reason = s.close_reason();
    r.has_origin = s.has_origin();
    r.origin = GeoOrigin{s.origin_latitude(), s.origin_longitude(), s.origin_altitude()};
    out->sites.push_back(std::move(r));
  }
  return true;
}

}  // namespace roadwork::dds

// ------------------------------------------------------------------------------------ roadworks, JPEG/PNG

namespace roadwork::dds {

roadwork_msgs::msg::dds_::Roadworks_ to_ros(const Roadworks& r, Timestamp stamp) {
  roadwork_msgs::msg::dds_::Roadworks_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id("map");
  m.vehicle_x(r.vehicle_pose.x);
  m.vehicle_y(r.vehicle_pose.y);
  m.vehicle_yaw(r.vehicle_pose.yaw);
  for (const Roadwork& s : r.sites) {
    roadwork_msgs::msg::dds_::Roadwork_ w;
    w.id(s.id);
    for (const RoadworkObject& o : s.objects) {
      roadwork_msgs::msg::dds_::RoadworkObject_ ro;
      ro.lidar_id(o.lidar_id);
      ro.class_id(o.class_id);
      ro.points_world(points(o.points_world));
      ro.ghost(o.ghost);
      ro.last_seen(to_ros_time(o.last_seen));
      w.objects().push_back(std::move(ro));
    }
    w.outline_world(points(s.outline_world));
    w.hull_world(points(s.hull_world));
    w.length_m(s.length_m);
    w.depth_m(s.depth_m);
    w.start_world(point(s.start_world));
    w.end_world(point(s.end_world));
    w.far_corner_world(point(s.far_corner_world));
    w.first_seen(to_ros_time(s.first_seen));
    w.last_seen(to_ros_time(s.last_seen));
    w.class_counts({s.class_counts[0], s.class_counts[1], s.class_counts[2], s.class_counts[3]});
    w.finished(s.finished);
    w.close_reason(s.close_reason);
    w.has_origin(s.has_origin);
    w.origin_latitude(s.origin.latitude);
    w.origin_longitude(s.origin.longitude);
    w.origin_altitude(s.origin.altitude);
    if (s.has_origin) {
      const geo::LocalFrame frame(s.origin);
      w.utm_zone(static_cast<std::uint8_t>(frame.utm_zone()));
      w.utm_north(frame.utm_north());
      for (const Vec2& v : s.hull_world) {
        const geo::Utm u = frame.to_utm(v);
        w.hull_utm().push_back(point(Vec2(u.easting, u.northing)));
      }
    }
    m.sites().push_back(std::move(w));
  }
  return m;
}

bool from_ros(const sensor_msgs::msg::dds_::CompressedImage_& m, Image* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  // "jpeg", "png", or ROS's "<encoding>; <jpeg|png> compressed <encoding>".
  const std::string& f = m.format();
  if (f.find("jpeg") == std::string::npos && f.find("jpg") == std::string::npos && f.find("png") == std::string::npos) {
    *why = "format '" + f + "' is neither jpeg nor png";
    return false;
  }
  if (m.data().empty()) {
    *why = "no data";
    return false;
  }
  const cv::Mat raw(1, static_cast<int>(m.data().size()), CV_8UC1, const_cast<std::uint8_t*>(m.data().data()));
  cv::Mat img;
  try {
    img = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    img.release();
  }
  if (img.empty() || img.depth() != CV_8U || (img.channels() != 1 && img.channels() != 3 && img.channels() != 4)) {
    *why = "the " + f + " data does not decode to an 8-bit image";
    return false;
  }
  if (img.channels() == 4) {
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
    img = bgr;
  }
  out->width = img.cols;
  out->height = img.rows;
  out->encoding = img.channels() == 1 ? "mono8" : "bgr8";
  out->step = img.cols * img.channels();
  out->data.resize(static_cast<size_t>(out->step) * img.rows);
  for (int y = 0; y < img.rows; ++y) std::memcpy(out->data.data() + static_cast<size_t>(y) * out->step, img.ptr(y), out->step);
  out->frame_id = m.header().frame_id();
  return true;
}

}  // namespace roadwork::dds

namespace roadwork::dds {

bool from_ros(const roadwork_msgs::msg::dds_::TruthBoxes_& m, TruthBoxes* out, Timestamp* stamp, std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  out->image_width = static_cast<int>(m.image_width());
  out->image_height = static_cast<int>(m.image_height());
  out->items.clear();
  for (const auto& b : m.items()) {
    TruthBox t;
    t.object_id = b.object_id();
    t.class_id = b.class_id();
    t.kind = b.kind();
    t.box = box_of(b);
    t.distance = b.distance();
    t.visible_fraction = b.visible_fraction();
    out->items.push_back(std::move(t));
  }
  return true;
}

roadwork_msgs::msg::dds_::TruthBoxes_ to_ros(const TruthBoxes& t, Timestamp stamp) {
  roadwork_msgs::msg::dds_::TruthBoxes_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id("camera");
  m.image_width(static_cast<std::uint32_t>(t.image_width));
  m.image_height(static_cast<std::uint32_t>(t.image_height));
  for (const TruthBox& b : t.items) {
    roadwork_msgs::msg::dds_::TruthBox_ r;
    r.object_id(b.object_id);
    r.class_id(b.class_id);
    r.kind(b.kind);
    put_box(r, b.box);
    r.distance(b.distance);
    r.visible_fraction(b.visible_fraction);
    m.items().push_back(std::move(r));
  }
  return m;
}

}  // namespace roadwork::dds

namespace roadwork::dds {

bool from_ros(const roadwork_msgs::msg::dds_::TrackedObjects_& m, TrackedObjects* out, Timestamp* stamp,
              std::string* why) {
  if (!from_ros_time(m.header().stamp(), stamp, why)) return false;
  out->threshold = m.threshold();
  out->speed = m.speed();
  out->vehicle_pose = Pose2{m.vehicle_x(), m.vehicle_y(), m.vehicle_yaw()};
  out->objects.clear();
  for (size_t i = 0; i < m.objects().size(); ++i) {
    const auto& o = m.objects()[i];
    if (!finite_points(o.contour_world()) || !std::isfinite(o.distance())) {
      *why = "tracked object " + std::to_string(i) + " has a non-finite number or a negative height";
      return false;
    }
    TrackedObject t;
    t.lidar_id = o.lidar_id();
    t.class_id = o.class_id();
    t.detections = o.detections();
    t.detected_now = o.detected_now();
    t.confirmed = o.confirmed();
    t.contour_world = polyline(o.contour_world());
    t.distance = o.distance();
    if (!from_ros_time(o.first_seen(), &t.first_seen, why) || !from_ros_time(o.last_seen(), &t.last_seen, why)) {
      *why = "tracked object " + std::to_string(i) + ": " + *why;
      return false;
    }
    out->objects.push_back(std::move(t));
  }
  return true;
}

roadwork_msgs::msg::dds_::TrackedObjects_ to_ros(const TrackedObjects& t, Timestamp stamp) {
  roadwork_msgs::msg::dds_::TrackedObjects_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id("map");
  m.threshold(t.threshold);
  m.speed(t.speed);
  m.vehicle_x(t.vehicle_pose.x);
  m.vehicle_y(t.vehicle_pose.y);
  m.vehicle_yaw(t.vehicle_pose.yaw);
  for (const TrackedObject& o : t.objects) {
    roadwork_msgs::msg::dds_::TrackedObject_ r;
    r.lidar_id(o.lidar_id);
    r.class_id(o.class_id);
    r.detections(o.detections);
    r.detected_now(o.detected_now);
    r.confirmed(o.confirmed);
    r.contour_world(points(o.contour_world));
    r.distance(o.distance);
    r.first_seen(to_ros_time(o.first_seen));
    r.last_seen(to_ros_time(o.last_seen));
    m.objects().push_back(std::move(r));
  }
  return m;
}

geometry_msgs::msg::dds_::PolygonStamped_ hull_polygon(const Roadwork& site, Timestamp stamp, const std::string& frame_id) {
  geometry_msgs::msg::dds_::PolygonStamped_ m;
  m.header().stamp(to_ros_time(stamp));
  m.header().frame_id(frame_id);
  for (const Vec2& v : site.hull_world) {
    geometry_msgs::msg::dds_::Point32_ p;
    p.x(static_cast<float>(v.x()));
    p.y(static_cast<float>(v.y()));
    p.z(0.0f);
    m.polygon().points().push_back(p);
  }
  return m;
}

}  // namespace roadwork::dds
