// wire/cdr: the recorder's CDR payloads are byte-for-byte what fastcdr serialises (so any CDR
// reader decodes them), the unused tails are zeros, decode_cdr reads them back, and the IDL texts
// are self-contained.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "evfuse/wire/cdr.hpp"

namespace evfuse::wire {
namespace {

/// @brief Random bytes over the whole sample, then the given count; padding stays as fastcdr
/// writes it (fastcdr never reads padding, so it is zeroed first).
template <class Msg>
std::unique_ptr<Msg> random_sample(std::uint32_t seed) {
  auto m = std::make_unique<Msg>();
  std::mt19937 rng(seed);
  auto* b = reinterpret_cast<unsigned char*>(m.get());
  for (std::size_t i = 0; i < sizeof(Msg); ++i) b[i] = static_cast<unsigned char>(rng());
  return m;
}

template <class PubSubType>
std::vector<std::byte> fastcdr(typename PubSubType::type& m) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&m, &payload));
  const auto* p = reinterpret_cast<const std::byte*>(payload.data);
  return {p, p + payload.length};
}

template <class Msg>
std::vector<std::byte> ours(const Msg& m) {
  const CdrParts parts = cdr_parts(m);
  std::vector<std::byte> out(cdr_header_le().begin(), cdr_header_le().end());
  out.insert(out.end(), parts.body.begin(), parts.body.end());
  out.resize(out.size() + parts.zero_tail, std::byte{0});
  return out;
}

/// @brief `m` with its unused tail zeroed as the encoding assumes.
template <class PubSubType, class Fix>
void check_type(Fix fix) {
  using Msg = typename PubSubType::type;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    auto m = random_sample<Msg>(seed);
    fix(*m, seed);
    const auto mine = ours(*m);
    EXPECT_EQ(mine, fastcdr<PubSubType>(*m)) << "seed " << seed;
    auto back = std::make_unique<Msg>();
    ASSERT_TRUE(decode_cdr(mine, *back).ok());
    EXPECT_EQ(ours(*back), mine);
    EXPECT_EQ(fastcdr<PubSubType>(*back), mine);
    // Into a used loan (the pool's old bytes): the sample reads and re-encodes the same.
    auto dirty = random_sample<Msg>(seed + 100);
    ASSERT_TRUE(decode_cdr(mine, *dirty).ok());
    EXPECT_EQ(ours(*dirty), mine);
  }
}

template <class Array>
void zero_from(Array& a, std::size_t n) {
  for (std::size_t i = n; i < a.size(); ++i) a[i] = {};
}

TEST(WireCdr, ImagePayloadIsFastcdrsWithAZeroTail) {
  check_type<ImageTopic>([](msg::Image& m, std::uint32_t seed) {
    m.data_size(1000 * seed);
    zero_from(m.data(), m.data_size());
  });
  auto m = std::make_unique<msg::Image>();
  m->data_size(100);
  const CdrParts p = cdr_parts(*m);
  EXPECT_EQ(p.body.size() + p.zero_tail, kImageMaxBytes + 64);  // header, fields, pixels
  EXPECT_EQ(p.zero_tail, kImageMaxBytes - 100);
}

TEST(WireCdr, EventPacketPayloadIsFastcdrsWithAZeroTail) {
  check_type<EventPacketTopic>([](msg::EventPacket& m, std::uint32_t seed) {
    m.count(777 * seed);
    zero_from(m.events(), m.count());
    for (std::size_t i = 0; i < m.count(); ++i) m.events()[i].reserved({0, 0, 0});
  });
}

TEST(WireCdr, ListsAndCalibrationArePayloadEqual) {
  check_type<DetectionsTopic>([](msg::DetectionList& m, std::uint32_t seed) {
    m.count(seed * 5);
    zero_from(m.detections(), m.count());
  });
  check_type<FusedObjectsTopic>([](msg::FusedObjectList& m, std::uint32_t seed) {
    m.count(seed * 3);
    zero_from(m.objects(), m.count());
  });
  check_type<TriggerPacketTopic>([](msg::TriggerPacket& m, std::uint32_t seed) {
    m.count(seed);
    zero_from(m.edges(), m.count());
  });
  check_type<ExtrinsicTopic>([](msg::ExtrinsicCalibration&, std::uint32_t) {});
}

TEST(WireCdr, HealthRoundTripsThroughFastcdr) {
  msg::ServiceHealth m;
  m.header().seq(42);
  m.service("recorder");
  m.state("running");
  m.rate_hz(12.5);
  m.detail("files=1 MB=2.0");
  std::vector<std::byte> cdr;
  encode_cdr(m, cdr);
  EXPECT_EQ(cdr[0], std::byte{0});
  EXPECT_EQ(cdr[1], std::byte{1});
  msg::ServiceHealth back;
  ASSERT_TRUE(decode_cdr(cdr, back).ok());
  EXPECT_EQ(back.header().seq(), 42u);
  EXPECT_EQ(back.service(), "recorder");
  EXPECT_EQ(back.detail(), "files=1 MB=2.0");
  EXPECT_DOUBLE_EQ(back.rate_hz(), 12.5);
  EXPECT_FALSE(decode_cdr(std::span<const std::byte>(cdr.data(), 2), back).ok());
}

TEST(WireCdr, WrongSizesAreErrors) {
  auto m = std::make_unique<msg::DetectionList>();
  std::vector<std::byte> cdr = ours(*m);
  cdr.resize(cdr.size() / 2);
  EXPECT_FALSE(decode_cdr(cdr, *m).ok());
  EXPECT_FALSE(decode_cdr(std::span<const std::byte>(cdr.data(), 3), *m).ok());
}

TEST(WireCdr, IdlTextsAreSelfContained) {
  for (MsgType t : kAllMsgTypes) {
    const MsgTypeInfo& info = msg_type_info(t);
    const std::string& idl = schema_idl(t);
    EXPECT_EQ(idl.find("#include"), std::string::npos) << info.name;
    EXPECT_NE(idl.find("struct SampleHeader"), std::string::npos) << info.name;
    const std::string root(info.schema_name.substr(info.schema_name.rfind(':') + 1));
    EXPECT_NE(idl.find("struct " + root + " {"), std::string::npos) << info.name;
    EXPECT_EQ(msg_type_from_name(info.name), t);
    EXPECT_EQ(msg_type_from_name(info.schema_name), t);
  }
}

TEST(WireCdr, TopicSpecs) {
  EXPECT_EQ(parse_topic_spec("evfuse/rgb/image")->type, MsgType::kImage);
  EXPECT_EQ(parse_topic_spec("evfuse/detections/xyz")->type, MsgType::kDetectionList);
  EXPECT_EQ(parse_topic_spec("site1/objects:FusedObjectList")->topic, "site1/objects");
  EXPECT_EQ(parse_topic_spec("a:evfuse::msg::ServiceHealth")->type, MsgType::kHealth);
  const auto bad = parse_topic_spec("site1/objects");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("TOPIC:TYPE"), std::string::npos);
  EXPECT_FALSE(parse_topic_spec("x:Nope").ok());
  EXPECT_EQ(default_topics().size(), 12u);
  for (const auto& t : default_topics()) EXPECT_TRUE(default_msg_type(t).has_value()) << t;
}

}  // namespace
}  // namespace evfuse::wire
