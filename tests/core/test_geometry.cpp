// SDK helpers: boxes, polylines, polygons, site measures, camera model, geo frames.
#include <gtest/gtest.h>

#include <random>
#include <utility>
#include <vector>

#include <roadwork/camera_model.h>
#include <roadwork/geo.h>
#include <roadwork/geometry.h>

#include "level_camera.h"

using namespace roadwork;
using namespace roadwork::geometry;

TEST(Geometry, IouAndWidthIou) {
  const Box a{0, 0, 10, 10}, b{5, 0, 15, 10}, c{0, 0, 10, 16};
  EXPECT_DOUBLE_EQ(iou(a, b), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(iou(a, Box{20, 20, 30, 30}), 0.0);
  // Equal widths, aligned bottoms: full IoU is the height ratio, width IoU ignores height.
  EXPECT_DOUBLE_EQ(iou(a, c), 10.0 / 16.0);
  EXPECT_DOUBLE_EQ(iou_x(a, c), 1.0);
  EXPECT_DOUBLE_EQ(iou_x(a, b), 5.0 / 15.0);
  EXPECT_DOUBLE_EQ(iou(Box{}, a), 0.0);
}

TEST(Geometry, Distances) {
  EXPECT_DOUBLE_EQ(point_segment_distance(Vec2(5, 3), Vec2(0, 0), Vec2(10, 0)), 3.0);
  EXPECT_DOUBLE_EQ(point_segment_distance(Vec2(-3, 4), Vec2(0, 0), Vec2(10, 0)), 5.0);
  EXPECT_DOUBLE_EQ(point_segment_distance(Vec2(1, 1), Vec2(2, 2), Vec2(2, 2)), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(segment_segment_distance(Vec2(0, 0), Vec2(1, 0), Vec2(0, 2), Vec2(1, 2)), 2.0);
  EXPECT_DOUBLE_EQ(segment_segment_distance(Vec2(0, 0), Vec2(2, 2), Vec2(0, 2), Vec2(2, 0)), 0.0);
  Vec2 pa, pb;
  ASSERT_TRUE(closest_points({Vec2(0, 0), Vec2(4, 0)}, {Vec2(6, 1), Vec2(6, 5)}, &pa, &pb));
  EXPECT_TRUE(pa.isApprox(Vec2(4, 0)));
  EXPECT_TRUE(pb.isApprox(Vec2(6, 1)));
  ASSERT_TRUE(closest_points({Vec2(1, 1)}, {Vec2(0, 0), Vec2(2, 0)}, &pa, &pb));
  EXPECT_TRUE(pb.isApprox(Vec2(1, 0)));
}

TEST(Geometry, ConvexHullAndPolygons) {
  Polyline pts{{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {2, 1}};
  Polyline hull = convex_hull(pts);
  ASSERT_EQ(hull.size(), 4u);
  EXPECT_DOUBLE_EQ(area(hull), 4.0);
  EXPECT_GT(signed_area(hull), 0.0) << "counter-clockwise";
  EXPECT_TRUE(point_in_polygon(Vec2(1, 1), hull));
  EXPECT_TRUE(point_in_polygon(Vec2(2, 1), hull)) << "boundary counts as inside";
  EXPECT_FALSE(point_in_polygon(Vec2(3, 1), hull));
  EXPECT_TRUE(polygon_contains(hull, {Vec2(0.5, 0.5), Vec2(1.5, 1.5)}));
  EXPECT_FALSE(polygon_contains(hull, {Vec2(0.5, 0.5), Vec2(2.5, 1.5)}));
  EXPECT_TRUE(polygons_overlap(hull, {Vec2(1, 1), Vec2(3, 1), Vec2(3, 3)}));
  EXPECT_FALSE(polygons_overlap(hull, {Vec2(5, 5), Vec2(6, 5), Vec2(6, 6)}));
  Polyline inter = convex_intersection(hull, convex_hull({Vec2(1, 1), Vec2(3, 1), Vec2(3, 3), Vec2(1, 3)}));
  EXPECT_NEAR(area(inter), 1.0, 1e-12);
  EXPECT_EQ(convex_hull({Vec2(0, 0), Vec2(1, 1)}).size(), 2u);
}

TEST(Geometry, SiteMeasureFollowsThePaper) {
  // First point at the origin, site 30 m long along x, 2.5 m deep.
  Polyline pts{{0, 0}, {0, 2.5}, {10, 0.2}, {20, 0.1}, {30, 0}};
  SiteMeasure m = measure_site(pts);
  EXPECT_DOUBLE_EQ(m.length, 30.0);
  EXPECT_EQ(m.far_index, 4u);
  EXPECT_DOUBLE_EQ(m.depth, 2.5);
  EXPECT_EQ(m.depth_index, 1u);
}

TEST(Geometry, ReferencePointsBreakTiesTheSameWay) {
  // A rectangular enclosure right of the driven line y = 0, driving along +x:
  // near-road corners (10,-2) and (16,-2), far corners (10,-5) and (16,-5).
  Polyline pts{{10, -2}, {10, -5}, {16, -5}, {16, -2}};
  ReferencePoints r = reference_points(pts, Vec2(13, 0), Vec2(1, 0));
  EXPECT_TRUE(r.start.isApprox(Vec2(10, -2)));
  EXPECT_TRUE(r.end.isApprox(Vec2(16, -2)));
  EXPECT_TRUE(r.far_corner.isApprox(Vec2(10, -5))) << "equal depth: the front corner wins";
  Vec2 p(0, 0), h(0, 0);
  ASSERT_TRUE(driving_frame({Vec2(0, 0), Vec2(20, 0), Vec2(40, 0)}, pts, &p, &h));
  EXPECT_TRUE(p.isApprox(Vec2(13, 0)));
  EXPECT_TRUE(h.isApprox(Vec2(1, 0)));
}

namespace {

// A barrier row along a bend of radius `radius`, right of the driven line y = 0 (driving +x):
// the road-facing face on the circle through (0, -2) bulging towards the road, the back face
// 0.4 m further out, sampled every `spacing` metres from arc length `phase` on.
Polyline bend_row(double radius, double spacing, double phase) {
  Polyline pts;
  const double half = 0.4 * radius;  // arc length either side of the apex
  for (double a = -half + phase; a <= half; a += spacing) {
    const double phi = a / radius;
    pts.emplace_back(radius * std::sin(phi), radius * std::cos(phi) - radius - 2.0);
    pts.emplace_back((radius - 0.4) * std::sin(phi), (radius - 0.4) * std::cos(phi) - radius - 2.0);
  }
  return pts;
}

}  // namespace

TEST(Geometry, FarCornerOfABendDoesNotDependOnTheSampling) {
  // On a smooth arc the deepest point has no corner to sit on: the best sample is wherever the
  // samples happen to be. The reference point must not move with the sampling, so that truth
  // (footprint corners every few metres) and detection (contour points) agree.
  const double radius = 120.0;
  const Vec2 centre(0, -radius - 2.0);
  double max_vertex_error = 0.0;
  for (const auto& [spacing, phase] : std::vector<std::pair<double, double>>{{2.9, 0.0}, {2.9, 1.6}, {0.7, 0.3}, {4.1, 2.2}}) {
    const Polyline pts = bend_row(radius, spacing, phase);
    const ReferencePoints r = reference_points(pts, Vec2(0, 0), Vec2(1, 0));
    // depth(start->end) - 0.1 s is the linear function g . p on the road side of the chord: its
    // maximum over the circle is where the outward normal is g.
    const Vec2 u = (r.end - r.start).normalized();
    const Vec2 g = (Vec2(-u.y(), u.x()) - 0.1 * Vec2(1, 0)).normalized();
    const Vec2 expected = centre + radius * g;
    EXPECT_NEAR((r.far_corner - expected).norm(), 0.0, 0.05) << "spacing " << spacing << " phase " << phase;
    double best = -1e9;
    Vec2 vertex(0, 0);
    for (const auto& p : pts)
      if (g.dot(p) > best) { best = g.dot(p); vertex = p; }
    max_vertex_error = std::max(max_vertex_error, (vertex - expected).norm());
  }
  EXPECT_GT(max_vertex_error, 0.5) << "the best sample alone is metres off: the case is a real one";
}

TEST(Geometry, FarCornerOfANoisyRowStaysAtItsCorner) {
  // A straight 30 m row 0.4 m deep seen through 3 cm noise: its hull has many nearly straight
  // vertices, but the far corner is the sharp front one, not a point fitted along the face.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.03);
  Polyline pts;
  for (double x = 10; x <= 40; x += 0.25) {
    pts.emplace_back(x + noise(rng), -2.0 + noise(rng));
    pts.emplace_back(x + noise(rng), -2.4 + noise(rng));
  }
  for (double y = -2.0; y >= -2.4; y -= 0.1) {
    pts.emplace_back(10 + noise(rng), y + noise(rng));
    pts.emplace_back(40 + noise(rng), y + noise(rng));
  }
  const ReferencePoints r = reference_points(pts, Vec2(25, 0), Vec2(1, 0));
  EXPECT_LT((r.far_corner - Vec2(10, -2.4)).norm(), 0.2);
  EXPECT_LT((r.start - Vec2(10, -2.0)).norm(), 0.2);
  EXPECT_LT((r.end - Vec2(40, -2.0)).norm(), 0.2);
}

TEST(Geometry, FarCornerWhereATaperMeetsARowIsTheCorner) {
  // A 12 m taper from the kerb line out to a row 2.4 m off it (an 11 degree corner), then 60 m
  // of row, sampled coarsely (element corners) and densely (contour points): the corner is a
  // corner, not a curve to be fitted, however finely the straight runs are sampled.
  std::mt19937 rng(3);
  for (const auto& [step, sd] : std::vector<std::pair<double, double>>{{2.0, 0.0}, {0.25, 0.0}, {0.25, 0.03}}) {
    std::normal_distribution<double> noise(0.0, sd > 0 ? sd : 1e-12);
    auto add = [&](Polyline* pts, double x, double y) { pts->emplace_back(x + noise(rng), y + noise(rng)); };
    Polyline pts;
    for (double x = 0; x <= 12 + 1e-9; x += step) add(&pts, x, -2.0 - 2.4 * x / 12);
    for (double x = 12 + step; x <= 72 + 1e-9; x += step) add(&pts, x, -4.4);
    for (double x = 0; x <= 72 + 1e-9; x += step) add(&pts, x, -2.0);
    const ReferencePoints r = reference_points(pts, Vec2(36, 0), Vec2(1, 0));
    EXPECT_LT((r.far_corner - Vec2(12, -4.4)).norm(), sd > 0 ? 0.3 : 1e-6) << "step " << step << " noise " << sd;
  }
}

TEST(CameraModel, ProjectsKnownPoints) {
  CameraInfo info = roadwork::test_support::level_camera();
  CameraModel cam(info);
  // Straight ahead at camera height: the principal point.
  auto px = cam.project(Vec3(21.5, 0, 1.4));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 910, 1e-9);
  EXPECT_NEAR(px->y(), 470, 1e-9);
  // 2 m to the left and on the ground, 20 m ahead of the camera.
  px = cam.project(Vec3(21.5, 2.0, 0.0));
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 910 - 1580 * 2.0 / 20.0, 1e-9);
  EXPECT_NEAR(px->y(), 470 + 1580 * 1.4 / 20.0, 1e-9);
  EXPECT_FALSE(cam.project(Vec3(0.0, 0, 1.4)).has_value()) << "behind the camera";
  // Pitching down moves the horizon up in the image.
  info.pitch = 0.05;
  CameraModel pitched(info);
  EXPECT_LT(pitched.project(Vec3(1000, 0, 1.4))->y(), 470);
  // Ray through a pixel comes back to the same pixel.
  const Vec3 ray = pitched.ray_vehicle(Vec2(300, 700));
  auto back = pitched.project(pitched.camera_position() + 15.0 * ray);
  ASSERT_TRUE(back.has_value());
  EXPECT_NEAR(back->x(), 300, 1e-6);
  EXPECT_NEAR(back->y(), 700, 1e-6);
}

TEST(CameraModel, DistortionRoundTrip) {
  CameraInfo info = roadwork::test_support::level_camera();
  info.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  CameraModel cam(info);
  const Vec2 px(100, 80);
  const Vec3 ray = cam.ray_camera(px);
  const Vec2 back = cam.project_camera(ray);
  EXPECT_NEAR(back.x(), px.x(), 1e-6);
  EXPECT_NEAR(back.y(), px.y(), 1e-6);
}

TEST(Geo, LocalFrameRoundTripsAndMatchesUtm) {
  GeoOrigin o;
  o.latitude = 52.4537;
  o.longitude = 13.2897;
  o.altitude = 40;
  geo::LocalFrame f(o);
  EXPECT_EQ(f.utm_zone(), 33);
  EXPECT_TRUE(f.utm_north());
  EXPECT_EQ(f.utm_zone_name(), "33N");
  EXPECT_EQ(f.utm_epsg(), 32633);
  const Vec2 p(123.25, -456.5);
  const auto ll = f.to_lonlat(p);
  EXPECT_LT((f.from_lonlat(ll) - p).norm(), 1e-4);
  // 100 m east of the origin is ~100 m east in UTM too (scale factor and convergence are small).
  const auto u0 = f.to_utm(Vec2(0, 0)), u1 = f.to_utm(Vec2(100, 0));
  EXPECT_NEAR(std::hypot(u1.easting - u0.easting, u1.northing - u0.northing), 100.0, 0.05);
  EXPECT_LT((f.from_utm(f.to_utm(p)) - p).norm(), 1e-4);
}
