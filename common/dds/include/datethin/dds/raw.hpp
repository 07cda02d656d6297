#pragma once
// Topics handled as serialized bytes, for the recorder and for byte-equality checks.
//
// The bytes are XCDR1 little-endian with the standard 4-byte encapsulation header (CDR_LE), made
// by Cyclone's own CDR stream code from the generated type's ops: the same encoding the wire uses
// for these (final, non-optional) types. Incoming bytes are validated (normalized) before they are
// read, so a malformed recording cannot crash a reader. A RawReader takes the bytes as received
// (dds_takecdr); the Cyclone 0.10 C API has no public way to get a topic's sertype, so a RawWriter
// still writes through a typed sample.

#include "datethin/dds/entity.hpp"
#include "datethin/dds/registry.hpp"

#include "datethin.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace datethin::dds {

// Zeroed memory for one sample of a type known only at run time, freed with its contents.
class ErasedSample {
 public:
  explicit ErasedSample(const TopicTypeInfo& type)
      : type_(&type), memory_(type.sample_size / sizeof(std::uint64_t) + 1, 0) {}
  ~ErasedSample() { dds_sample_free(get(), type_->descriptor, DDS_FREE_CONTENTS); }
  ErasedSample(const ErasedSample&) = delete;
  ErasedSample& operator=(const ErasedSample&) = delete;
  [[nodiscard]] void* get() { return memory_.data(); }
  [[nodiscard]] const void* get() const { return memory_.data(); }

 private:
  const TopicTypeInfo* type_;
  // uint64 words: 8-byte aligned like the C structs, and every byte zero (a vector of
  // max_align_t would copy long doubles and leave their padding bytes undefined).
  std::vector<std::uint64_t> memory_;
};

struct RawSample {
  std::vector<std::uint8_t> bytes;
  dds_sample_info_t info{};
  datethin_Header header{};  // every topic type starts with one
};

class RawTopic {
 public:
  RawTopic(const Participant& participant, const TopicTypeInfo& type);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] const TopicTypeInfo& type() const { return *type_; }

  // Sample (of this topic's C type) -> bytes, and back (into zeroed memory; the caller frees
  // contents with dds_sample_free). deserialize returns false on malformed bytes.
  [[nodiscard]] std::vector<std::uint8_t> serialize(const void* sample) const;
  [[nodiscard]] bool deserialize(std::span<const std::uint8_t> bytes, void* sample) const;

 private:
  const TopicTypeInfo* type_;
  Entity entity_;
};

// The same, without a topic: serialize / validate-and-read with a type's descriptor.
std::vector<std::uint8_t> serialize_sample(const TopicTypeInfo& type, const void* sample);
bool deserialize_sample(const TopicTypeInfo& type, std::span<const std::uint8_t> bytes,
                        void* sample);

// The Header at the start of any topic sample's bytes; false when they do not begin with one.
bool read_header(std::span<const std::uint8_t> bytes, datethin_Header& header);

template <class T>
std::vector<std::uint8_t> serialize(const T& sample);  // defined for topic types in raw.cpp

class RawReader {
 public:
  RawReader(const Participant& participant, const TopicTypeInfo& type);
  // Valid samples only, as the bytes that arrived; instance-state notifications are skipped.
  [[nodiscard]] std::vector<RawSample> take(std::uint32_t max = 64) const;
  [[nodiscard]] const RawTopic& topic() const { return topic_; }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] std::uint32_t take_lost_count() const;
  [[nodiscard]] std::uint32_t take_rejected_count() const;
  [[nodiscard]] std::uint32_t matched() const;

 private:
  RawTopic topic_;
  Entity entity_;
};

class RawWriter {
 public:
  RawWriter(const Participant& participant, const TopicTypeInfo& type);
  void write(std::span<const std::uint8_t> bytes) const;  // throws Error on malformed bytes
  [[nodiscard]] const RawTopic& topic() const { return topic_; }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] std::uint32_t matched() const;
  bool wait_for_matched(std::uint32_t count, std::chrono::nanoseconds timeout) const;

 private:
  RawTopic topic_;
  Entity entity_;
};

}  // namespace datethin::dds
