// A graph between two ROS 2 peers made with the bare Fast DDS API (the generated types and the
// plain DDS calls, none of the project's transport code): nav_msgs/Odometry built field by field
// is published on rt/vehicle/odom, goes through dds.odometry_in -> dds.odometry_out
// (tests/dds/graphs/odometry_relay.yaml) and is read back on rt/roadwork/odom. Loopback only.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "nav_msgs/msg/OdometryPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using Odom = nav_msgs::msg::dds_::Odometry_;

// A participant on 127.0.0.1 only, configured by hand as a third party would.
fdds::DomainParticipant* loopback_participant(int domain) {
  fdds::DomainParticipantQos qos;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = 64;  // this process makes many participants, one per test
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t local;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(local, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(local);
  qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(local);
  qos.wire_protocol().default_unicast_locator_list.push_back(local);
  return fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
}

// Reliable, transient local, keep all: nothing lost, late joiners included (plain DDS QoS).
template <class Qos>
Qos lossless(Qos q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  return q;
}

Odom message(int i) {
  Odom m;
  m.header().stamp().sec(100 + i / 10);
  m.header().stamp().nanosec(static_cast<std::uint32_t>((i % 10) * 100000000));
  m.header().frame_id("odom");
  m.child_frame_id("base_link");
  m.pose().pose().position().x(1.5 * i);
  m.pose().pose().position().y(-0.25 * i);
  const double yaw = 0.1 * i;
  m.pose().pose().orientation().z(std::sin(0.5 * yaw));
  m.pose().pose().orientation().w(std::cos(0.5 * yaw));
  m.twist().twist().linear().x(10.0 + i);
  m.twist().twist().angular().z(0.01 * i);
  return m;
}

bool wait_for(const std::function<bool()>& ok, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return ok();
}

TEST(DdsOdometry, ABareRos2PeerFeedsTheGraphAndReadsWhatItPublishes) {
  const int domain = 100 + static_cast<int>(getpid() % 100);
  constexpr int kCount = 10;
  fdds::DomainParticipant* peer = loopback_participant(domain);
  ASSERT_NE(peer, nullptr);
  fdds::TypeSupport type(new nav_msgs::msg::dds_::Odometry_PubSubType());
  ASSERT_EQ(type.get_type_name(), "nav_msgs::msg::dds_::Odometry_");  // the ROS 2 type name
  type.register_type(peer);
  fdds::Topic* in_topic = peer->create_topic("rt/vehicle/odom", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* out_topic = peer->create_topic("rt/roadwork/odom", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = peer->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* sub = peer->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  // Matching is seen by each side on its own: the first messages may leave before the graph's
  // reader knows this writer. Transient-local durability on both ends delivers them anyway.
  const fdds::DataWriterQos wq = lossless(fdds::DATAWRITER_QOS_DEFAULT);
  const fdds::DataReaderQos rq = lossless(fdds::DATAREADER_QOS_DEFAULT);
  fdds::DataWriter* writer = pub->create_datawriter(in_topic, wq);
  fdds::DataReader* reader = sub->create_datareader(out_topic, rq);
  ASSERT_TRUE(writer && reader);

  // The peer publishes once the graph's reader has matched, one message every 20 ms.
  std::atomic<bool> sent_all{false};
  std::thread publisher([&] {
    fdds::PublicationMatchedStatus st;
    wait_for([&] { return writer->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0; }, 15);
    for (int i = 0; i < kCount; ++i) {
      Odom m = message(i);
      writer->write(&m);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    sent_all = true;
  });

  roadwork::testing::GraphRunner g("tests/dds/graphs/odometry_relay.yaml");
  g.set("domain", std::to_string(domain)).set("count", std::to_string(kCount)).set("transient_local", "true");
  g.collect("odom").realtime();
  const roadwork::Status st = g.run();
  publisher.join();
  ASSERT_TRUE(st.is_ok()) << g.errors();
  EXPECT_TRUE(sent_all);

  // What the graph received, converted to the SDK's odometry.
  const auto got = g.packets_as<roadwork::Odometry>("odom");
  ASSERT_EQ(got.size(), static_cast<size_t>(kCount));
  const auto& packets = g.packets("odom");
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(packets[i].timestamp(), (100 + i / 10) * 1000000000LL + (i % 10) * 100000000LL);
    EXPECT_DOUBLE_EQ(got[i]->pose.x, 1.5 * i);
    EXPECT_DOUBLE_EQ(got[i]->pose.y, -0.25 * i);
    EXPECT_NEAR(got[i]->pose.yaw, 0.1 * i, 1e-12);
    EXPECT_DOUBLE_EQ(got[i]->speed, 10.0 + i);
    EXPECT_DOUBLE_EQ(got[i]->yaw_rate, 0.01 * i);
  }

  // And what the graph published, read back as a ROS 2 subscriber would.
  std::vector<Odom> back;
  wait_for([&] {
    Odom m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) back.push_back(m);
    return back.size() >= static_cast<size_t>(kCount);
  }, 10);
  ASSERT_EQ(back.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    const Odom want = message(i);
    EXPECT_EQ(back[i].header().stamp().sec(), want.header().stamp().sec());
    EXPECT_EQ(back[i].header().stamp().nanosec(), want.header().stamp().nanosec());
    EXPECT_EQ(back[i].header().frame_id(), "map");
    EXPECT_EQ(back[i].child_frame_id(), "base_link");
    EXPECT_DOUBLE_EQ(back[i].pose().pose().position().x(), 1.5 * i);
    EXPECT_NEAR(back[i].pose().pose().orientation().z(), want.pose().pose().orientation().z(), 1e-12);
    EXPECT_NEAR(back[i].pose().pose().orientation().w(), want.pose().pose().orientation().w(), 1e-12);
    EXPECT_DOUBLE_EQ(back[i].twist().twist().linear().x(), 10.0 + i);
  }
  peer->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(peer);
}

}  // namespace

namespace {

// A publisher that goes away and comes back: the graph keeps running and takes up the new one.
TEST(DdsOdometry, APublisherThatLeavesAndComesBackIsTakenUpAgain) {
  const int domain = 20 + static_cast<int>(getpid() % 70);
  fdds::DomainParticipant* peer = loopback_participant(domain);
  ASSERT_NE(peer, nullptr);
  fdds::TypeSupport type(new nav_msgs::msg::dds_::Odometry_PubSubType());
  type.register_type(peer);
  fdds::Topic* topic = peer->create_topic("rt/vehicle/odom", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* pub = peer->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  const fdds::DataWriterQos wq = lossless(fdds::DATAWRITER_QOS_DEFAULT);

  std::thread publisher([&] {
    int next = 0;
    for (int round = 0; round < 2; ++round) {
      fdds::DataWriter* writer = pub->create_datawriter(topic, wq);
      fdds::PublicationMatchedStatus st;
      wait_for([&] { return writer->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0; }, 15);
      for (int i = 0; i < 3; ++i) {
        Odom m = message(next++);
        writer->write(&m);
      }
      writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
      pub->delete_datawriter(writer);  // gone ...
      std::this_thread::sleep_for(std::chrono::milliseconds(500));  // ... for half a second
    }
  });
  roadwork::testing::GraphRunner g("tests/dds/graphs/odometry_relay.yaml");
  g.set("domain", std::to_string(domain)).set("count", "6").set("transient_local", "true");
  g.set("odom_out.wait_for_readers", "0");  // nobody reads the relay's output here
  g.collect("odom").realtime();
  const roadwork::Status st = g.run();
  publisher.join();
  ASSERT_TRUE(st.is_ok()) << g.errors();
  const auto got = g.packets_as<roadwork::Odometry>("odom");
  ASSERT_EQ(got.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(got[i]->speed, 10.0 + i);
  peer->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(peer);
}

}  // namespace

#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace {

// Camera frames through dds.image_in -> dds.image_out (which writes straight from the SDK
// image): a plain ROS 2 subscriber gets the peer's pixels, sizes and stamps back unchanged.
TEST(DdsImage, FramesFromABarePeerComeBackThroughTheGraphUnchanged) {
  const int domain = 100 + static_cast<int>((getpid() + 37) % 100);
  constexpr int kCount = 5;
  fdds::DomainParticipant* peer = loopback_participant(domain);
  ASSERT_NE(peer, nullptr);
  fdds::TypeSupport type(new sensor_msgs::msg::dds_::Image_PubSubType());
  type.register_type(peer);
  fdds::Topic* in = peer->create_topic("rt/vehicle/image", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Topic* out = peer->create_topic("rt/roadwork/image", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  const fdds::DataWriterQos wq = lossless(fdds::DATAWRITER_QOS_DEFAULT);
  const fdds::DataReaderQos rq = lossless(fdds::DATAREADER_QOS_DEFAULT);
  fdds::DataWriter* writer = peer->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(in, wq);
  fdds::DataReader* reader = peer->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(out, rq);
  ASSERT_TRUE(writer && reader);
  auto frame = [](int i) {
    sensor_msgs::msg::dds_::Image_ m;
    m.header().stamp().sec(50 + i);
    m.header().frame_id("camera");
    m.width(64);
    m.height(48);
    m.encoding(i % 2 ? "rgb8" : "bgr8");
    m.step(64 * 3);
    std::vector<std::uint8_t> px(64 * 3 * 48);
    for (size_t k = 0; k < px.size(); ++k) px[k] = static_cast<std::uint8_t>(k * 13 + i);
    m.data(px);
    return m;
  };
  std::thread publisher([&] {
    fdds::PublicationMatchedStatus st;
    wait_for([&] { return writer->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK && st.current_count > 0; }, 15);
    for (int i = 0; i < kCount; ++i) {
      auto m = frame(i);
      writer->write(&m);
    }
  });
  roadwork::testing::GraphRunner g("tests/dds/graphs/image_relay.yaml");
  g.set("domain", std::to_string(domain)).set("count", std::to_string(kCount)).set("transient_local", "true");
  g.realtime();
  const roadwork::Status st = g.run();
  publisher.join();
  ASSERT_TRUE(st.is_ok()) << g.errors();
  std::vector<sensor_msgs::msg::dds_::Image_> back;
  wait_for([&] {
    sensor_msgs::msg::dds_::Image_ m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) back.push_back(m);
    return back.size() >= static_cast<size_t>(kCount);
  }, 10);
  ASSERT_EQ(back.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    const auto want = frame(i);
    EXPECT_EQ(back[i].header().stamp().sec(), want.header().stamp().sec());
    EXPECT_EQ(back[i].encoding(), want.encoding());
    EXPECT_EQ(back[i].width(), 64u);
    EXPECT_EQ(back[i].step(), want.step());
    EXPECT_EQ(back[i].data(), want.data());
  }
  peer->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(peer);
}

}  // namespace

#include "geometry_msgs/msg/PolygonStampedPubSubTypes.h"

namespace {

// Each finished site's hull as geometry_msgs/PolygonStamped, read by a plain ROS 2 subscriber
// that joined before the drive (the topic is latched, so it may as well join after).
TEST(DdsHulls, EveryFinishedSiteArrivesAsAPolygonStamped) {
  const int domain = 100 + static_cast<int>((getpid() + 59) % 100);
  fdds::DomainParticipant* peer = loopback_participant(domain);
  ASSERT_NE(peer, nullptr);
  fdds::TypeSupport type(new geometry_msgs::msg::dds_::PolygonStamped_PubSubType());
  ASSERT_EQ(type.get_type_name(), "geometry_msgs::msg::dds_::PolygonStamped_");
  type.register_type(peer);
  fdds::Topic* topic = peer->create_topic("rt/roadwork/hulls", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  const fdds::DataReaderQos rq = lossless(fdds::DATAREADER_QOS_DEFAULT);
  fdds::DataReader* reader = peer->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(topic, rq);
  ASSERT_NE(reader, nullptr);

  roadwork::testing::GraphRunner g("tests/dds/graphs/hulls.yaml");
  g.set("domain", std::to_string(domain)).set("hulls.wait_for_readers", "1").collect("roadworks/finished");
  ASSERT_TRUE(g.run().is_ok()) << g.errors();
  std::vector<roadwork::Roadwork> sites;
  for (const auto& r : g.packets_as<roadwork::Roadworks>("roadworks/finished"))
    sites.insert(sites.end(), r->sites.begin(), r->sites.end());
  ASSERT_FALSE(sites.empty());

  std::vector<geometry_msgs::msg::dds_::PolygonStamped_> got;
  wait_for([&] {
    geometry_msgs::msg::dds_::PolygonStamped_ m;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) got.push_back(m);
    return got.size() >= sites.size();
  }, 10);
  ASSERT_EQ(got.size(), sites.size());
  for (size_t i = 0; i < sites.size(); ++i) {
    EXPECT_EQ(got[i].header().frame_id(), "map");
    ASSERT_EQ(got[i].polygon().points().size(), sites[i].hull_world.size());
    for (size_t k = 0; k < sites[i].hull_world.size(); ++k) {
      EXPECT_NEAR(got[i].polygon().points()[k].x(), sites[i].hull_world[k].x(), 1e-4);
      EXPECT_NEAR(got[i].polygon().points()[k].y(), sites[i].hull_world[k].y(), 1e-4);
    }
  }
  peer->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(peer);
}

}  // namespace

#include <fastdds/dds/publisher/qos/PublisherQos.hpp>

namespace {

// Partitions keep fleets apart on one domain: the graph's reader in partition car7 gets what a
// writer in car7 sends, and one in another partition gets nothing.
TEST(DdsOdometry, OnlyReadersOfTheWritersPartitionGetItsMessages) {
  const int domain = 100 + static_cast<int>((getpid() + 71) % 100);
  fdds::DomainParticipant* peer = loopback_participant(domain);
  ASSERT_NE(peer, nullptr);
  fdds::TypeSupport type(new nav_msgs::msg::dds_::Odometry_PubSubType());
  type.register_type(peer);
  fdds::Topic* topic = peer->create_topic("rt/vehicle/odom", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
  pq.partition().push_back("car7");
  const fdds::DataWriterQos wq = lossless(fdds::DATAWRITER_QOS_DEFAULT);
  fdds::DataWriter* writer = peer->create_publisher(pq)->create_datawriter(topic, wq);
  ASSERT_NE(writer, nullptr);
  for (int i = 0; i < 3; ++i) {
    Odom m = message(i);
    writer->write(&m);
  }
  for (const std::string partition : {"car7", "car8"}) {
    roadwork::testing::GraphRunner g("tests/dds/graphs/odometry_relay.yaml");
    g.set("domain", std::to_string(domain)).set("count", "3").set("transient_local", "true");
    // The matching reader ends at its third message; a generous idle limit keeps a slow discovery on a
    // loaded machine from reading as "nothing came". The other reader can only time out.
    const bool matching = partition == "car7";
    g.set("partition", partition).set("odom_in.idle_timeout_s", matching ? "20" : "2");
    g.set("odom_out.wait_for_readers", "0");
    g.collect("odom").realtime();
    ASSERT_TRUE(g.run().is_ok()) << g.errors();
    EXPECT_EQ(g.packets("odom").size(), matching ? 3u : 0u) << partition;
  }
  peer->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(peer);
}

}  // namespace
