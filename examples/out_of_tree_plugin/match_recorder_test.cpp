// Unit test of the MatchRecorder node with the SDK's NodeRunner.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>
#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "match_recorder.h"

TEST(MatchRecorder, WritesOneLinePerFrameWithContoursAndPose) {
  auto contours = std::make_shared<roadwork::ContourBoxes>();
  roadwork::ContourBox box;
  box.lidar_id = 42;
  box.contour_world = {roadwork::Vec2(10.0, 2.0), roadwork::Vec2(10.5, 2.0)};
  contours->boxes.push_back(box);
  roadwork::Matches matches;
  roadwork::Match m;
  m.lidar_id = 42;
  m.class_id = roadwork::kBarrier;
  m.box_index = 0;
  matches.items.push_back(m);
  matches.contours = contours;
  roadwork::Odometry odom;
  odom.speed = 13.9;

  auto runner = roadwork::testing::NodeRunner::of<acme::MatchRecorder>("acme.match_recorder");
  runner.push("ODOM", 100, odom);
  runner.push("MATCHES", 100, matches);
  runner.push("MATCHES", 200, roadwork::Matches{});  // nothing matched: no line
  ASSERT_TRUE(runner.run().is_ok());

  std::ifstream in(runner.out_dir() + "/matches.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["matches"][0]["lidar_id"], 42);
  EXPECT_EQ(j["matches"][0]["class"], "barrier");
  EXPECT_EQ(j["matches"][0]["contour_world"][1][0], 10.5);
  EXPECT_EQ(j["odom"]["speed"], 13.9);
  EXPECT_FALSE(std::getline(in, line)) << "one line for one frame with matches";
}
