// Every topic type: plain/bounded as intended, and for plain types the C++ layout equals the
// CDR layout (sizeof == getMaxCdrSerializedSize), which data sharing relies on (Fast-DDS #2777).
#include <gtest/gtest.h>

#include "evfuse/msg/DetectionsPubSubTypes.h"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/FusedObjectsPubSubTypes.h"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/msg/TriggersPubSubTypes.h"

namespace {

template <class PubSub>
void expect_plain() {
  using T = typename PubSub::type;
  PubSub type;
  EXPECT_TRUE(type.is_plain()) << type.getName();
  EXPECT_TRUE(type.is_bounded()) << type.getName();
  EXPECT_EQ(sizeof(T), T::getMaxCdrSerializedSize()) << type.getName();
  EXPECT_EQ(sizeof(T) % 8, 0u) << type.getName();
}

TEST(MsgLayout, SensorStreamsArePlainAndPadded) {
  expect_plain<evfuse::msg::ImagePubSubType>();
  expect_plain<evfuse::msg::EventPacketPubSubType>();
  expect_plain<evfuse::msg::TriggerPacketPubSubType>();
}

TEST(MsgLayout, ResultTopicsArePlainAndPadded) {
  expect_plain<evfuse::msg::DetectionListPubSubType>();
  expect_plain<evfuse::msg::FusedObjectListPubSubType>();
  expect_plain<evfuse::msg::ExtrinsicCalibrationPubSubType>();
}

TEST(MsgLayout, HealthIsBoundedButNotPlain) {
  evfuse::msg::ServiceHealthPubSubType type;
  EXPECT_TRUE(type.is_bounded());
  EXPECT_FALSE(type.is_plain());
}

TEST(MsgLayout, CapacitiesMatchDesign) {
  EXPECT_EQ(EVFUSE_IMAGE_MAX_BYTES, 1920u * 1200u * 3u);
  EXPECT_EQ(sizeof(evfuse::msg::CdEvent), 16u);
  EXPECT_EQ(sizeof(evfuse::msg::CdEvent) * EVFUSE_EVENT_PACKET_CAPACITY, 1u << 20);
  EXPECT_EQ(sizeof(evfuse::msg::SampleHeader), 24u);
}

}  // namespace
