// dds::WaitSet: one wait over several readers, reporting which hold samples; a wake() from
// another thread ends a wait at once; a timeout reports nothing.
#include <unistd.h>

#include <thread>

#include <gtest/gtest.h>

#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/dds/waitset.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/HealthPubSubTypes.h"

namespace evfuse::dds {
namespace {

const std::filesystem::path kProfiles = EVFUSE_SOURCE_DIR "/deploy/dds/evfuse_profiles.xml";

std::string unique_topic(const std::string& name) {
  return "evfuse/test/" + std::to_string(getpid()) + "/ws/" + name;
}

template <class S, class P>
bool wait_matched(const S& sub, const P& pub) {
  for (int i = 0; i < 300 && (sub.matched() == 0 || pub.matched() == 0); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return sub.matched() > 0 && pub.matched() > 0;
}

using std::chrono::milliseconds;

TEST(WaitSet, ReportsWhichReaderHoldsSamplesAndWakesOnRequest) {
  auto part = Participant::create({0, kProfiles, "evfuse_local", "test-waitset"});
  ASSERT_TRUE(part.ok()) << part.error().message;
  const auto ta = unique_topic("calib"), tb = unique_topic("health");
  auto a = Subscriber<msg::ExtrinsicCalibrationPubSubType>::create(*part, ta, "calibration_reader");
  auto b = Subscriber<msg::ServiceHealthPubSubType>::create(*part, tb, "health_reader");
  auto pa = Publisher<msg::ExtrinsicCalibrationPubSubType>::create(*part, ta, "calibration_writer");
  auto pb = Publisher<msg::ServiceHealthPubSubType>::create(*part, tb, "health_writer");
  ASSERT_TRUE(a.ok() && b.ok() && pa.ok() && pb.ok());
  ASSERT_TRUE(wait_matched(*a, *pa) && wait_matched(*b, *pb));
  {
    WaitSet ws;
    const std::size_t ia = ws.attach(*a), ib = ws.attach(*b);
    EXPECT_EQ(ia, 0U);
    EXPECT_EQ(ib, 1U);

    const auto t0 = std::chrono::steady_clock::now();
    const Ready none = ws.wait(milliseconds(100));
    EXPECT_TRUE(none.none());
    EXPECT_FALSE(none.woken);
    EXPECT_GE(std::chrono::steady_clock::now() - t0, milliseconds(90));

    msg::ServiceHealth h;
    h.service("x");
    ASSERT_TRUE(pb->write(h));
    const Ready r = ws.wait(milliseconds(5000));
    EXPECT_FALSE(r.has(ia));
    EXPECT_TRUE(r.has(ib));
    EXPECT_EQ(b->take()->size(), 1U);

    msg::ExtrinsicCalibration c;
    ASSERT_TRUE(pa->write(c));
    const Ready r2 = ws.wait(milliseconds(5000));
    EXPECT_TRUE(r2.has(ia));
    EXPECT_FALSE(r2.has(ib));  // taken: no longer ready
    EXPECT_EQ(a->take()->size(), 1U);

    std::thread waker([&ws] {
      std::this_thread::sleep_for(milliseconds(50));
      ws.wake();
    });
    const auto t1 = std::chrono::steady_clock::now();
    const Ready w = ws.wait(milliseconds(10000));
    waker.join();
    EXPECT_TRUE(w.woken);
    EXPECT_TRUE(w.none());
    EXPECT_LT(std::chrono::steady_clock::now() - t1, milliseconds(5000));
    EXPECT_FALSE(ws.wait(milliseconds(10)).woken);  // the guard was reset
  }
}

}  // namespace
}  // namespace evfuse::dds
