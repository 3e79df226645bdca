#pragma once
/// @file
/// @brief The evfuse topic types as recordings see them: their IDL text (MCAP schema, encoding
/// "omgidl"), their DDS profiles, and their CDR payloads (MCAP message encoding "cdr": XCDR1
/// with the 4-byte encapsulation header, as Fast DDS puts it on the wire).
///
/// The plain types (every type but ServiceHealth) have the same layout in memory as in CDR, so a
/// sample is encoded by copying its bytes; the unused tail of its fixed-size array (entries past
/// `count`, pixels past `data_size`) is encoded as zeros without being read. ServiceHealth goes
/// through fastcdr.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/wire/topics.hpp"

namespace evfuse::wire {

/// @brief The IDL types a topic can carry.
enum class MsgType {
  kImage,
  kEventPacket,
  kTriggerPacket,
  kDetectionList,
  kFusedObjectList,
  kExtrinsic,
  kHealth,
};

/// @brief Every MsgType, in declaration order.
inline constexpr MsgType kAllMsgTypes[] = {MsgType::kImage,           MsgType::kEventPacket,
                                           MsgType::kTriggerPacket,   MsgType::kDetectionList,
                                           MsgType::kFusedObjectList, MsgType::kExtrinsic,
                                           MsgType::kHealth};

/// @brief What recorders and replayers need to know of a type.
struct MsgTypeInfo {
  MsgType type;
  std::string_view name;            ///< short name ("Image"), as in --topics TOPIC:Image
  std::string_view schema_name;     ///< fully qualified IDL name ("evfuse::msg::Image")
  std::string_view idl_file;        ///< idl/<file>.idl that defines it
  std::string_view writer_profile;  ///< data_writer profile in deploy/dds/evfuse_profiles.xml
  std::string_view reader_profile;  ///< data_reader profile
  bool plain;                       ///< fixed layout (zero-copy); ServiceHealth is not
  std::size_t max_cdr_size;         ///< largest CDR payload, encapsulation included
};

/// @brief The facts of one type.
const MsgTypeInfo& msg_type_info(MsgType type);

/// @brief A type by short name ("Image") or schema name ("evfuse::msg::Image").
std::optional<MsgType> msg_type_from_name(std::string_view name);

/// @brief The type the default topic name carries (`evfuse/rgb/image` -> Image,
/// `evfuse/detections/<any>` -> DetectionList, ...); nullopt for other names.
std::optional<MsgType> default_msg_type(std::string_view topic);

/// @brief Every topic of a default deployment (deploy/config), in data-flow order.
const std::vector<std::string>& default_topics();

/// @brief A topic and its type, from "TOPIC" (a default name) or "TOPIC:TYPE".
struct TopicSpec {
  std::string topic;
  MsgType type = MsgType::kImage;
};

/// @brief Parses "TOPIC" or "TOPIC:TYPE"; the error names the text and the known types.
Result<TopicSpec> parse_topic_spec(const std::string& text);

/// @brief The IDL text recorded as the schema of `type` (its file with Header.idl inlined).
const std::string& schema_idl(MsgType type);

/// @brief Size of the encapsulation header that starts every CDR payload.
inline constexpr std::size_t kCdrHeaderBytes = 4;

/// @brief A CDR payload to be written: the header and the significant bytes of the sample,
/// then `zero_tail` zero bytes (the unused tail of its fixed-size array).
struct CdrParts {
  std::span<const std::byte> body;  ///< the sample's bytes, not including the header
  std::size_t zero_tail = 0;
};

/// @brief The little-endian CDR encapsulation header (00 01 00 00).
std::span<const std::byte, kCdrHeaderBytes> cdr_header_le();

/// @brief The significant bytes of a plain sample (views its memory; no copy).
CdrParts cdr_parts(const msg::Image& m);
CdrParts cdr_parts(const msg::EventPacket& m);
CdrParts cdr_parts(const msg::TriggerPacket& m);
CdrParts cdr_parts(const msg::DetectionList& m);
CdrParts cdr_parts(const msg::FusedObjectList& m);
CdrParts cdr_parts(const msg::ExtrinsicCalibration& m);

/// @brief Serialises a health sample (header included) into `out` (replacing its content).
void encode_cdr(const msg::ServiceHealth& m, std::vector<std::byte>& out);

/// @brief Decodes a CDR payload into a sample of a plain type (`out` may be a loaned sample).
/// Little-endian payloads of the exact size are copied: every field, and of the fixed-size array
/// only the entries the sample declares used (count, data_size; the rest of `out` is left as
/// it is); others go through fastcdr. The error says what is wrong (size, header).
Status decode_cdr(std::span<const std::byte> cdr, msg::Image& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::EventPacket& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::TriggerPacket& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::DetectionList& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::FusedObjectList& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::ExtrinsicCalibration& out);
Status decode_cdr(std::span<const std::byte> cdr, msg::ServiceHealth& out);

}  // namespace evfuse::wire
