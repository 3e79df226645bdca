// Publisher/Subscriber wrappers in one process: loans, validation, profiles, late joiners.
#include <unistd.h>

#include <optional>
#include <thread>

#include <gtest/gtest.h>

#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::dds {
namespace {

const std::filesystem::path kProfiles = EVFUSE_SOURCE_DIR "/deploy/dds/evfuse_profiles.xml";

std::string unique_topic(const std::string& name) {
  return "evfuse/test/" + std::to_string(getpid()) + "/" + name;
}

std::shared_ptr<Participant> make_participant() {
  auto p = Participant::create({0, kProfiles, "evfuse_local", "test"});
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().message);
  return p.ok() ? p.value() : nullptr;
}

template <class S, class P>
bool wait_matched(const S& sub, const P& pub) {
  for (int i = 0; i < 300 && (sub.matched() == 0 || pub.matched() == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return sub.matched() > 0 && pub.matched() > 0;
}

TEST(Participant, UnknownProfileIsAClearError) {
  auto p = Participant::create({0, kProfiles, "no_such_profile", "test"});
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("no participant profile 'no_such_profile'"), std::string::npos);
  auto missing = Participant::create({0, "/nonexistent.xml", "evfuse_local", "test"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("/nonexistent.xml"), std::string::npos);
}

TEST(PubSub, UnknownEndpointProfileIsAClearError) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  auto pub = Publisher<msg::ImagePubSubType>::create(part, unique_topic("x"), "nope_writer");
  ASSERT_FALSE(pub.ok());
  EXPECT_NE(pub.error().message.find("no data_writer profile 'nope_writer'"), std::string::npos);
}

TEST(PubSub, LoanedImagesArriveIntactAndInOrder) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  const auto topic = unique_topic("image");
  auto sub = Subscriber<msg::ImagePubSubType>::create(part, topic, "sensor_reader");
  auto pub = Publisher<msg::ImagePubSubType>::create(part, topic, "sensor_writer");
  ASSERT_TRUE(sub.ok() && pub.ok());
  ASSERT_TRUE(wait_matched(*sub, *pub));
  std::vector<std::uint64_t> seqs;
  for (std::uint64_t seq = 0; seq < 3; ++seq) {
    auto loan = pub->loan();
    ASSERT_TRUE(loan.has_value());
    (*loan)->header().seq(seq);
    (*loan)->data_size(4);
    for (int i = 0; i < 4; ++i) (*loan)->data()[i] = static_cast<std::uint8_t>(seq * 10 + i);
    ASSERT_TRUE(pub->publish(std::move(*loan)));
    ASSERT_TRUE(sub->wait(std::chrono::seconds(2)));
    auto batch = sub->take();
    ASSERT_EQ(batch->size(), 1u);
    EXPECT_EQ((*batch)[0].data()[3], seq * 10 + 3);
    EXPECT_TRUE(batch->still_valid(0));
    seqs.push_back((*batch)[0].header().seq());
  }
  EXPECT_EQ(seqs, (std::vector<std::uint64_t>{0, 1, 2}));
  EXPECT_EQ(sub->stats().received, 3u);
  EXPECT_EQ(sub->stats().overwritten, 0u);
}

TEST(PubSub, DiscardedLoansAreNotPublished) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  const auto topic = unique_topic("discard");
  auto sub = Subscriber<msg::ImagePubSubType>::create(part, topic, "sensor_reader");
  auto pub = Publisher<msg::ImagePubSubType>::create(part, topic, "sensor_writer");
  ASSERT_TRUE(sub.ok() && pub.ok());
  ASSERT_TRUE(wait_matched(*sub, *pub));
  for (int i = 0; i < 20; ++i) {
    auto loan = pub->loan();  // returned to the pool by the destructor
    ASSERT_TRUE(loan.has_value()) << i;
  }
  EXPECT_FALSE(sub->wait(std::chrono::milliseconds(200)));
  EXPECT_EQ(pub->loan_failures(), 0u);
}

// A writer whose pool is lost (Fast DDS 2.9.1 loses slots to aborted writes) is replaced by a
// new one on the same topic; the reader matches it and the stream goes on, samples intact.
TEST(PubSub, ARecreatedWriterCarriesTheStreamOn) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  const auto topic = unique_topic("recreate");
  auto sub = Subscriber<msg::ImagePubSubType>::create(part, topic, "sensor_reader");
  auto pub = Publisher<msg::ImagePubSubType>::create(part, topic, "sensor_writer");
  ASSERT_TRUE(sub.ok() && pub.ok());
  ASSERT_TRUE(wait_matched(*sub, *pub));
  const auto send_and_take = [&](std::uint64_t seq) -> std::optional<std::uint64_t> {
    auto loan = pub->loan();
    if (!loan) return std::nullopt;
    (*loan)->header().seq(seq);
    (*loan)->data_size(2);
    (*loan)->data()[1] = static_cast<std::uint8_t>(seq + 7);
    if (!pub->publish(std::move(*loan)) || !sub->wait(std::chrono::seconds(2))) return std::nullopt;
    auto batch = sub->take();
    if (batch->size() != 1 || (*batch)[0].data()[1] != seq + 7 || !batch->still_valid(0)) {
      return std::nullopt;
    }
    return (*batch)[0].header().seq();
  };
  EXPECT_EQ(send_and_take(1), std::optional<std::uint64_t>(1));
  std::vector<Publisher<msg::ImagePubSubType>::Loan> held;  // exhaust the pool
  for (int i = 0; i < 20; ++i) {
    auto l = pub->loan();
    if (!l) break;
    held.push_back(std::move(*l));
  }
  EXPECT_EQ(held.size(), 6u);  // max_samples 4 + extra_samples 2
  EXPECT_EQ(pub->loan_failures(), 1u);
  held.clear();
  ASSERT_TRUE(pub->recreate());
  EXPECT_EQ(pub->recreations(), 1u);
  ASSERT_TRUE(wait_matched(*sub, *pub));
  EXPECT_EQ(send_and_take(2), std::optional<std::uint64_t>(2));
  EXPECT_EQ(sub->matched(), 1);  // the old writer is gone
}

TEST(PubSub, CalibrationReachesLateJoiners) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  const auto topic = unique_topic("extrinsic");
  auto pub =
      Publisher<msg::ExtrinsicCalibrationPubSubType>::create(part, topic, "calibration_writer");
  ASSERT_TRUE(pub.ok());
  msg::ExtrinsicCalibration c;
  c.transform({2, 0, 10, 0, 2, 20, 0, 0, 1});
  c.reprojection_error_px(0.5);
  ASSERT_TRUE(pub->write(c));
  auto sub =
      Subscriber<msg::ExtrinsicCalibrationPubSubType>::create(part, topic, "calibration_reader");
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(sub->wait(std::chrono::seconds(3)));
  auto batch = sub->take();
  ASSERT_EQ(batch->size(), 1u);
  EXPECT_DOUBLE_EQ((*batch)[0].transform()[2], 10.0);
  EXPECT_DOUBLE_EQ((*batch)[0].reprojection_error_px(), 0.5);
}

TEST(PubSub, NonPlainHealthIsWrittenByCopy) {
  auto part = make_participant();
  ASSERT_TRUE(part);
  const auto topic = unique_topic("health");
  auto sub = Subscriber<msg::ServiceHealthPubSubType>::create(part, topic, "health_reader");
  auto pub = Publisher<msg::ServiceHealthPubSubType>::create(part, topic, "health_writer");
  ASSERT_TRUE(sub.ok() && pub.ok());
  ASSERT_TRUE(wait_matched(*sub, *pub));
  EXPECT_FALSE(pub->loan().has_value());  // not plain: no loans
  msg::ServiceHealth h;
  h.service("camera_1");
  h.rate_hz(49.5);
  ASSERT_TRUE(pub->write(h));
  ASSERT_TRUE(sub->wait(std::chrono::seconds(2)));
  auto batch = sub->take();
  ASSERT_EQ(batch->size(), 1u);
  EXPECT_EQ((*batch)[0].service().to_string(), "camera_1");
  EXPECT_DOUBLE_EQ((*batch)[0].rate_hz(), 49.5);
}

}  // namespace
}  // namespace evfuse::dds
