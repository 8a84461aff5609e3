// SDK helpers: boxes, polylines, polygons, site measures, camera model, geo frames.
#include <gtest/gtest.h>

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
  Vec2 p, h;
  ASSERT_TRUE(driving_frame({Vec2(0, 0), Vec2(20, 0), Vec2(40, 0)}, pts, &p, &h));
  EXPECT_TRUE(p.isApprox(Vec2(13, 0)));
  EXPECT_TRUE(h.isApprox(Vec2(1, 0)));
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
