#include "datethin/dds/raw.hpp"

#include "cdr.hpp"
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/qos.hpp"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

namespace datethin::dds {
namespace {
using detail::kCdrLe;
using detail::kXcdr1;
using detail::SerdataRef;

// Whether `bytes` are CDR_LE with a body: every topic type starts with a Header (strings,
// numbers), so no sample has an empty body. The body check also keeps an empty vector's null
// data() from Cyclone's stream functions (UBSan, found by fuzz/recording_file on a recording
// holding a bare 4-byte encapsulation header).
bool is_cdr_le_with_body(std::span<const std::uint8_t> bytes) {
  return bytes.size() > 4 && std::memcmp(bytes.data(), kCdrLe, 2) == 0;
}

// Validates (normalises in place) `size` bytes of XCDR1 body against `ops`, then reads them into
// `sample`; false on malformed bytes.
bool normalize_and_read(char* body, std::uint32_t size, const std::uint32_t* ops, void* sample) {
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(body, &offset, size, false, kXcdr1, ops) == nullptr) return false;
  dds_istream_t is;
  dds_istream_init(&is, size, body, kXcdr1);
  (void)dds_stream_read(&is, static_cast<char*>(sample), ops);
  dds_istream_fini(&is);
  return true;
}

// The wire form pads the body to a multiple of 4 and says how many bytes it added in the
// encapsulation options (the low two bits, XTypes 7.6.3.1.2). Dropped, with the options, so the
// bytes are exactly serialize_sample's, as recordings have always held them.
void drop_wire_padding(std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 4) return;
  const std::size_t padding = bytes[3] & 0x3U;
  if (padding < bytes.size() - 4) bytes.resize(bytes.size() - padding);
  bytes[2] = 0;
  bytes[3] = 0;
}

}  // namespace

std::vector<std::uint8_t> serialize_sample(const TopicTypeInfo& type, const void* sample) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, kXcdr1);
  (void)dds_stream_writeLE(&os, static_cast<const char*>(sample), type.descriptor->m_ops);
  std::vector<std::uint8_t> out(4 + os.x.m_index);
  std::memcpy(out.data(), kCdrLe, 4);
  if (os.x.m_index) std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

bool deserialize_sample(const TopicTypeInfo& type, std::span<const std::uint8_t> bytes,
                        void* sample) {
  if (!is_cdr_le_with_body(bytes)) return false;
  std::vector<char> body(bytes.begin() + 4, bytes.end());
  return normalize_and_read(body.data(), static_cast<std::uint32_t>(body.size()),
                            type.descriptor->m_ops, sample);
}

#define DATETHIN_SERIALIZE(T)                                                 \
  template <>                                                                 \
  std::vector<std::uint8_t> serialize<T>(const T& sample) {                   \
    return serialize_sample(*find_topic_type(TopicTraits<T>::name), &sample); \
  }
DATETHIN_SERIALIZE(datethin_CameraFrame)
DATETHIN_SERIALIZE(datethin_SonarReading)
DATETHIN_SERIALIZE(datethin_BunchTruth)
DATETHIN_SERIALIZE(datethin_TaskParameters)
DATETHIN_SERIALIZE(datethin_ThrowRequest)
DATETHIN_SERIALIZE(datethin_MetaParameters)
DATETHIN_SERIALIZE(datethin_Trajectory)
DATETHIN_SERIALIZE(datethin_TaskOutcome)
DATETHIN_SERIALIZE(datethin_TaskCancel)
DATETHIN_SERIALIZE(datethin_ArmState)
DATETHIN_SERIALIZE(datethin_SafetyStop)
DATETHIN_SERIALIZE(datethin_ServiceStatus)
DATETHIN_SERIALIZE(datethin_SimClock)
#undef DATETHIN_SERIALIZE

RawTopic::RawTopic(const Participant& participant, const TopicTypeInfo& type)
    : type_(&type),
      entity_(check_entity(
          dds_create_topic(participant.handle(), type.descriptor, std::string(type.name).c_str(),
                           topic_qos(type.profile).get(), nullptr),
          "create topic")) {}

std::vector<std::uint8_t> RawTopic::serialize(const void* sample) const {
  return serialize_sample(*type_, sample);
}

bool RawTopic::deserialize(std::span<const std::uint8_t> bytes, void* sample) const {
  return deserialize_sample(*type_, bytes, sample);
}

RawReader::RawReader(const Participant& participant, const TopicTypeInfo& type)
    : topic_(participant, type),
      entity_(check_entity(dds_create_reader(participant.handle(), topic_.handle(),
                                             reader_qos(type.profile).get(), nullptr),
                           "create reader")) {}

bool read_header(std::span<const std::uint8_t> bytes, datethin_Header& header) {
  // Every topic type is a final struct whose first member is the Header, so the CDR of a sample
  // begins with the CDR of its Header: read with the Header's own ops, the rest is left alone. The
  // prefix is copied (normalising works in place); 256 bytes hold the longest Header (two
  // 64-character strings and three 8-byte numbers, with padding: 168 bytes).
  if (!is_cdr_le_with_body(bytes)) return false;
  std::array<char, 256> prefix{};
  const auto size = static_cast<std::uint32_t>(std::min(prefix.size(), bytes.size() - 4));
  std::memcpy(prefix.data(), bytes.data() + 4, size);
  header = datethin_Header{};
  return normalize_and_read(prefix.data(), size, datethin_Header_desc.m_ops, &header);
}

std::vector<RawSample> RawReader::take(std::uint32_t max) const {
  // The bytes as they arrived (dds_takecdr): one copy of the serialized sample, where taking the
  // typed sample and serializing it again cost a deserialization, an allocation of the sample's
  // sequences and a serialization (three copies of a 3.7 MB camera frame, on the core that
  // sensor-fusion shares with the recorder).
  std::vector<RawSample> out;
  for (std::uint32_t i = 0; i < max; ++i) {
    ddsi_serdata* data[1] = {nullptr};
    dds_sample_info_t info{};
    const dds_return_t n =
        check(dds_takecdr(entity_.handle(), data, 1, &info, DDS_ANY_STATE), "take");
    if (n == 0) break;
    const SerdataRef ref(data[0]);
    if (!info.valid_data || ref.get() == nullptr) continue;
    RawSample s;
    s.info = info;
    s.bytes.resize(ddsi_serdata_size(ref.get()));
    ddsi_serdata_to_ser(ref.get(), 0, s.bytes.size(), s.bytes.data());
    drop_wire_padding(s.bytes);
    // Cyclone validated the sample on receipt; a prefix that does not read as a Header would be
    // a sample of another type, which the reader's topic rules out.
    if (!read_header(s.bytes, s.header)) {
      throw Error(
          "take " + std::string(topic_.type().name) + ": a sample without a readable Header",
          DDS_RETCODE_ERROR);
    }
    out.push_back(std::move(s));
  }
  return out;
}
std::uint32_t RawReader::take_lost_count() const {
  dds_sample_lost_status_t st{};
  check(dds_get_sample_lost_status(entity_.handle(), &st), "sample lost status");
  return st.total_count_change;
}
std::uint32_t RawReader::take_rejected_count() const {
  dds_sample_rejected_status_t st{};
  check(dds_get_sample_rejected_status(entity_.handle(), &st), "sample rejected status");
  return st.total_count_change;
}
std::uint32_t RawReader::matched() const {
  dds_subscription_matched_status_t st{};
  check(dds_get_subscription_matched_status(entity_.handle(), &st), "subscription matched status");
  return st.current_count;
}

RawWriter::RawWriter(const Participant& participant, const TopicTypeInfo& type)
    : topic_(participant, type),
      entity_(check_entity(dds_create_writer(participant.handle(), topic_.handle(),
                                             writer_qos(type.profile).get(), nullptr),
                           "create writer")) {}

void RawWriter::write(std::span<const std::uint8_t> bytes) const {
  ErasedSample sample(topic_.type());
  if (!topic_.deserialize(bytes, sample.get())) {
    throw Error("write " + std::string(topic_.type().name) + ": malformed bytes",
                DDS_RETCODE_BAD_PARAMETER);
  }
  check(dds_write(entity_.handle(), sample.get()), "write");
}

std::uint32_t RawWriter::matched() const {
  dds_publication_matched_status_t st{};
  check(dds_get_publication_matched_status(entity_.handle(), &st), "publication matched status");
  return st.current_count;
}

bool RawWriter::wait_for_matched(std::uint32_t count, std::chrono::nanoseconds timeout) const {
  return wait_for_status(
      entity_.handle(), DDS_PUBLICATION_MATCHED_STATUS, [&] { return matched() >= count; },
      timeout);
}

}  // namespace datethin::dds
