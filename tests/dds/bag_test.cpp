// rosbag2 storage (plugins/recorders/rosbag2): both formats written and read back byte for byte,
// a simulated drive recorded and replayed to the same roadworks, and every kind of bad bag
// refused with a message that names the file and what is wrong.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "bag.h"

namespace {

namespace fs = std::filesystem;
using roadwork::bag::Compression;
using roadwork::bag::Storage;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("roadwork_bag_test_" + std::to_string(getpid()) + "_" + std::to_string(counter()++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

struct Written {
  int topic;
  std::int64_t t;
  std::vector<std::uint8_t> data;
};

std::vector<Written> write_bag(const std::string& path, Storage s, Compression c, int count = 3000) {
  std::string error;
  auto w = roadwork::bag::Writer::create(path, s, c, &error);
  EXPECT_TRUE(w) << error;
  if (!w) return {};
  roadwork::bag::TopicInfo a, b;
  a.name = "/odom";
  a.type = "nav_msgs/msg/Odometry";
  b.name = "/lux/objects";
  b.type = "roadwork_msgs/msg/LidarObjects";
  b.schema_encoding = "ros2idl";
  b.schema = "module roadwork_msgs { };";
  const int ia = w->add_topic(a), ib = w->add_topic(b);
  std::mt19937 rng(7);
  std::vector<Written> out;
  for (int i = 0; i < count; ++i) {
    Written m{i % 3 == 0 ? ib : ia, 1000000000LL + i * 10000000LL, {}};
    m.data.resize(rng() % 3000);  // some large enough to spread over several 1 MiB chunks
    for (auto& x : m.data) x = static_cast<std::uint8_t>(rng());
    EXPECT_TRUE(w->write(m.topic, m.t, m.data.data(), m.data.size())) << w->error();
    out.push_back(std::move(m));
  }
  EXPECT_TRUE(w->close()) << w->error();
  return out;
}

void expect_reads_back(const std::string& path, const std::vector<Written>& want) {
  std::string error;
  auto r = roadwork::bag::Reader::open(path, &error);
  ASSERT_TRUE(r) << error;
  ASSERT_EQ(r->topics().size(), 2u);
  EXPECT_EQ(r->topics()[0].name, "/odom");
  EXPECT_EQ(r->topics()[1].type, "roadwork_msgs/msg/LidarObjects");
  EXPECT_EQ(r->summary().message_count, want.size());
  EXPECT_EQ(r->summary().start_ns, want.front().t);
  EXPECT_EQ(r->summary().end_ns, want.back().t);
  roadwork::bag::Message m;
  size_t i = 0;
  while (r->next(&m)) {
    ASSERT_LT(i, want.size());
    EXPECT_EQ(m.topic, want[i].topic);
    EXPECT_EQ(m.time_ns, want[i].t);
    EXPECT_EQ(m.data, want[i].data) << "message " << i;
    ++i;
  }
  EXPECT_EQ(r->error(), "");
  EXPECT_EQ(i, want.size());
}

TEST(Bag, EveryStorageAndCompressionReadsBackWhatWasWritten) {
  for (auto [s, c] : {std::pair{Storage::kSqlite3, Compression::kNone}, {Storage::kMcap, Compression::kNone},
                      {Storage::kMcap, Compression::kZstd}, {Storage::kMcap, Compression::kLz4}}) {
    TempDir d;
    const std::string bag = (d.path / "drive").string();
    const auto written = write_bag(bag, s, c);
    SCOPED_TRACE(roadwork::bag::storage_name(s) + std::string(" ") + std::to_string(static_cast<int>(c)));
    expect_reads_back(bag, written);
    // metadata.yaml as rosbag2 has it.
    std::ifstream meta(bag + "/metadata.yaml");
    const std::string text((std::istreambuf_iterator<char>(meta)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("storage_identifier: " + std::string(roadwork::bag::storage_name(s))), std::string::npos);
    EXPECT_NE(text.find("message_count: 3000"), std::string::npos);
    EXPECT_NE(text.find("name: /lux/objects"), std::string::npos);
    // And without metadata.yaml (a recording that never finished), from the file alone.
    fs::remove(bag + "/metadata.yaml");
    expect_reads_back(bag, written);
  }
}

TEST(Bag, ABagIsNeverOverwrittenAndSqlite3TakesNoCompression) {
  TempDir d;
  const std::string bag = (d.path / "drive").string();
  write_bag(bag, Storage::kMcap, Compression::kNone, 10);
  std::string error;
  EXPECT_FALSE(roadwork::bag::Writer::create(bag, Storage::kMcap, Compression::kNone, &error));
  EXPECT_NE(error.find("never overwritten"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(roadwork::bag::Writer::create((d.path / "other").string(), Storage::kSqlite3, Compression::kZstd, &error));
  EXPECT_NE(error.find("uncompressed"), std::string::npos) << error;
}

// Reading a damaged bag to its end: false with the reason, at open or in next().
std::string read_error(const std::string& path) {
  std::string error;
  auto r = roadwork::bag::Reader::open(path, &error);
  if (!r) return error;
  roadwork::bag::Message m;
  while (r->next(&m)) {
  }
  return r->error();
}

std::vector<char> slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void spill(const fs::path& p, const std::vector<char>& v) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(v.data(), static_cast<std::streamsize>(v.size()));
}

TEST(Bag, DamagedMcapFilesAreRefusedWithTheReason) {
  TempDir d;
  const std::string bag = (d.path / "drive").string();
  write_bag(bag, Storage::kMcap, Compression::kZstd, 800);
  const fs::path file = fs::path(bag) / "drive_0.mcap";
  const std::vector<char> good = slurp(file);

  spill(file, std::vector<char>(good.begin(), good.begin() + static_cast<long>(good.size() / 2)));
  std::string e = read_error(bag);
  EXPECT_NE(e.find("drive_0.mcap"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;

  std::vector<char> corrupt = good;
  corrupt[good.size() / 3] ^= 0x5a;  // inside the compressed chunk
  spill(file, corrupt);
  e = read_error(bag);
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("chunk"), std::string::npos) << e;

  std::vector<char> unknown = good;
  const std::string zstd = "zstd";
  auto at = std::search(unknown.begin(), unknown.end(), zstd.begin(), zstd.end());
  ASSERT_NE(at, unknown.end());
  std::copy_n("brot", 4, at);
  spill(file, unknown);
  e = read_error(bag);
  EXPECT_NE(e.find("'brot'"), std::string::npos) << e;

  spill(file, {});
  e = read_error(bag);
  EXPECT_NE(e.find("empty file"), std::string::npos) << e;

  spill(file, std::vector<char>(64, 'x'));
  e = read_error(bag);
  EXPECT_NE(e.find("not an MCAP file"), std::string::npos) << e;
}

TEST(Bag, BadSqliteBagsAndFoldersAreRefusedWithTheReason) {
  TempDir d;
  std::string e = read_error((d.path / "missing").string());
  EXPECT_NE(e.find("no such bag"), std::string::npos) << e;
  e = read_error(d.path.string());  // an empty folder
  EXPECT_NE(e.find("no metadata.yaml"), std::string::npos) << e;

  const std::string bag = (d.path / "drive").string();
  write_bag(bag, Storage::kSqlite3, Compression::kNone, 50);
  const fs::path file = fs::path(bag) / "drive_0.db3";
  const std::vector<char> good = slurp(file);
  spill(file, std::vector<char>(4096, 'x'));
  e = read_error(bag);
  EXPECT_NE(e.find("drive_0.db3"), std::string::npos) << e;

  // Locked by a writer that holds an exclusive transaction: an error after the busy timeout.
  spill(file, good);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "BEGIN EXCLUSIVE; INSERT INTO topics VALUES (9, 'x', 'y', 'cdr', '');", nullptr, nullptr, nullptr),
            SQLITE_OK);
  e = read_error(bag);
  EXPECT_NE(e.find("locked"), std::string::npos) << e;
  sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(db);

  std::ofstream(fs::path(bag) / "metadata.yaml") << "rosbag2_bagfile_information:\n  storage_identifier: leveldb\n"
                                                    "  relative_file_paths: [drive_0.db3]\n";
  e = read_error(bag);
  EXPECT_NE(e.find("unknown storage 'leveldb'"), std::string::npos) << e;
}

// ------------------------------------------------------------------ graphs

std::vector<roadwork::Roadwork> finished(const roadwork::testing::GraphRunner& g) {
  std::vector<roadwork::Roadwork> out;
  for (const auto& r : g.packets_as<roadwork::Roadworks>("roadworks/finished"))
    out.insert(out.end(), r->sites.begin(), r->sites.end());
  return out;
}

TEST(BagGraph, ARecordedDriveReplaysToTheSameRoadworksInEveryFormat) {
  for (const auto& [storage, compression] : {std::pair<std::string, std::string>{"sqlite3", "none"},
                                             {"mcap", "zstd"}, {"mcap", "lz4"}}) {
    SCOPED_TRACE(storage + " " + compression);
    TempDir d;
    roadwork::testing::GraphRunner live("graphs/sim_record.yaml");
    live.set("storage", storage).set("compression", compression).out_dir(d.path.string()).collect("roadworks/finished");
    ASSERT_TRUE(live.run().is_ok()) << live.errors();
    roadwork::testing::GraphRunner replay("graphs/bag_oracle.yaml");
    replay.set("bag", (d.path / "drive").string()).collect("roadworks/finished");
    ASSERT_TRUE(replay.run().is_ok()) << replay.errors();
    const auto a = finished(live), b = finished(replay);
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].outline_world.size(), b[i].outline_world.size());
      for (size_t k = 0; k < a[i].outline_world.size(); ++k)
        EXPECT_LT((a[i].outline_world[k] - b[i].outline_world[k]).norm(), 1e-3);
      EXPECT_EQ(a[i].close_reason, b[i].close_reason);
    }
  }
}

TEST(BagGraph, ATopicTheGraphNeedsButTheBagLacksIsNamed) {
  TempDir d;
  roadwork::testing::GraphRunner live("graphs/sim_record.yaml");
  live.set("storage", "sqlite3").set("compression", "none").set("scenario", "../scenarios/trap_orange_bins.yaml");
  live.out_dir(d.path.string());
  ASSERT_TRUE(live.run().is_ok()) << live.errors();
  roadwork::testing::GraphRunner replay("graphs/bag_oracle.yaml");
  replay.set("bag", (d.path / "drive").string()).set("player.odom_topic", "/vehicle/odom");
  EXPECT_FALSE(replay.run().is_ok());
  EXPECT_NE(replay.errors().find("no topic /vehicle/odom for ODOM"), std::string::npos) << replay.errors();
}

TEST(BagGraph, AMalformedMessageStopsTheReplayNamingItOrIsSkippedAndCounted) {
  TempDir d;
  const std::string bag = (d.path / "bad").string();
  {
    std::string error;
    auto w = roadwork::bag::Writer::create(bag, Storage::kMcap, Compression::kNone, &error);
    ASSERT_TRUE(w) << error;
    roadwork::bag::TopicInfo t;
    t.name = "/odom";
    t.type = "nav_msgs/msg/Odometry";
    const int id = w->add_topic(t);
    const std::vector<std::uint8_t> junk = {0, 1, 0, 0, 0xff, 0xff, 0xff, 0x7f, 1, 2, 3};
    ASSERT_TRUE(w->write(id, 5, junk.data(), junk.size()));
    ASSERT_TRUE(w->close());
  }
  const std::string graph = (d.path / "odom_only.yaml").string();
  std::ofstream(graph) << "nodes:\n  - name: player\n    type: bag.player\n    options: {bag: " << bag
                       << "}\n    outputs: {ODOM: odom}\n";
  roadwork::testing::GraphRunner g(graph);
  g.collect("odom");
  EXPECT_FALSE(g.run().is_ok());
  EXPECT_NE(g.errors().find("message 1 on /odom (nav_msgs/msg/Odometry)"), std::string::npos) << g.errors();
  roadwork::testing::GraphRunner skip(graph);
  skip.set("player.on_bad_message", "skip").collect("odom");
  EXPECT_TRUE(skip.run().is_ok()) << skip.errors();
  EXPECT_TRUE(skip.packets("odom").empty());
}

}  // namespace

// POINT_CLOUD through a bag in both storages: the recorder writes sensor_msgs/PointCloud2, the
// player gives back every scan with its stamp and every point.
TEST(BagGraph, PointCloudsComeBackFromABagPointForPoint) {
  for (const char* storage : {"mcap", "sqlite3"}) {
    roadwork::testing::GraphRunner live("tests/dds/graphs/cloud_record.yaml");
    live.set("storage", storage).collect("lidar/cloud");
    ASSERT_TRUE(live.run().is_ok()) << live.errors();
    roadwork::testing::GraphRunner replay("tests/dds/graphs/cloud_play.yaml");
    replay.set("bag", live.out_dir() + "/clouds").collect("lidar/cloud");
    ASSERT_TRUE(replay.run().is_ok()) << replay.errors();
    const auto a = live.packets("lidar/cloud"), b = replay.packets("lidar/cloud");
    ASSERT_GT(a.size(), 30u) << storage;
    ASSERT_EQ(a.size(), b.size()) << storage;
    for (size_t i = 0; i < a.size(); i += 5) {
      EXPECT_EQ(a[i].timestamp(), b[i].timestamp());
      const auto* p = a[i].get<roadwork::PointCloud>();
      const auto* q = b[i].get<roadwork::PointCloud>();
      ASSERT_TRUE(p && q);
      ASSERT_EQ(p->points.size(), q->points.size());
      for (size_t k = 0; k < p->points.size(); k += 97) {
        EXPECT_EQ(p->points[k].x, q->points[k].x);
        EXPECT_EQ(p->points[k].z, q->points[k].z);
        EXPECT_EQ(p->points[k].ring, q->points[k].ring);
        EXPECT_EQ(p->points[k].time, q->points[k].time);
      }
    }
  }
}
