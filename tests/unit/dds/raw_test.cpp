#include "datethin/dds/raw.hpp"
#include "datethin/dds/json.hpp"

#include <gtest/gtest.h>

using namespace datethin::dds;

TEST(Cdr, RoundTripIsByteStable) {
  Owned<datethin_Trajectory> t;
  t->task_id = 99;
  set_string(t->arm_id, "arm-1");
  auto wps = allocate(t->waypoints, 50);
  for (std::size_t i = 0; i < wps.size(); ++i) wps[i].t_s = 0.01 * static_cast<double>(i);
  const auto bytes = serialize(*t);
  ASSERT_GT(bytes.size(), 50u * 8u);
  EXPECT_EQ(bytes[1], 0x01);  // CDR_LE

  const auto* type = find_topic_type("Trajectory");
  Owned<datethin_Trajectory> back;
  ASSERT_TRUE(deserialize_sample(*type, bytes, back.get()));
  EXPECT_EQ(back->task_id, 99u);
  EXPECT_EQ(back->waypoints._length, 50u);
  EXPECT_EQ(serialize(*back), bytes);
  EXPECT_EQ(to_json(*back), to_json(*t));
}

TEST(Cdr, MalformedBytesAreRefused) {
  Owned<datethin_CameraFrame> f;
  allocate(f->pixels, 1000);
  auto bytes = serialize(*f);
  const auto* type = find_topic_type("CameraFrame");
  for (const std::size_t cut :
       {std::size_t{0}, std::size_t{3}, std::size_t{10}, bytes.size() / 2, bytes.size() - 1}) {
    Owned<datethin_CameraFrame> back;
    EXPECT_FALSE(deserialize_sample(*type, std::span(bytes.data(), cut), back.get()))
        << "cut at " << cut;
  }
  bytes[0] = 0x7f;  // unknown encapsulation
  Owned<datethin_CameraFrame> back;
  EXPECT_FALSE(deserialize_sample(*type, bytes, back.get()));
}

TEST(Cdr, EveryTopicTypeRoundTrips) {
  for (const auto& type : topic_types()) {
    ErasedSample a(type);
    const auto bytes = serialize_sample(type, a.get());
    ErasedSample b(type);
    EXPECT_TRUE(deserialize_sample(type, bytes, b.get())) << type.name << " size " << bytes.size();
  }
}

TEST(Cdr, BareEncapsulationHeaderIsRefusedForEveryType) {
  // Found by fuzz/recording_file: a recorded sample of just the 4-byte header reached Cyclone's
  // dds_stream_normalize_data with a null buffer (undefined behaviour; UBSan in the asan preset).
  const std::vector<std::uint8_t> bare{0x00, 0x01, 0x00, 0x00};
  for (const auto& type : topic_types()) {
    ErasedSample sample(type);
    EXPECT_FALSE(deserialize_sample(type, bare, sample.get())) << type.name;
  }
}

TEST(Cdr, TheHeaderReadsFromTheStartOfEveryTopicsBytes) {
  // The recorder takes samples as bytes (dds_takecdr) and reads only their Header: for each topic
  // type the Header read from the bytes is the one serialized, whatever follows it.
  for (const auto& type : topic_types()) {
    ErasedSample s(type);
    auto* h = static_cast<datethin_Header*>(s.get());
    set_string(h->producer, "sensor-fusion");
    set_string(h->instance, std::string(type.name) + "-instance");
    h->sequence_number = 12345678901ULL;
    h->source_time_ns = -7;
    h->wall_time_ns = 1'700'000'000'123'456'789LL;
    const auto bytes = serialize_sample(type, s.get());
    datethin_Header back{};
    ASSERT_TRUE(read_header(bytes, back)) << type.name;
    EXPECT_EQ(get_string(back.producer), "sensor-fusion") << type.name;
    EXPECT_EQ(get_string(back.instance), std::string(type.name) + "-instance") << type.name;
    EXPECT_EQ(back.sequence_number, 12345678901ULL) << type.name;
    EXPECT_EQ(back.source_time_ns, -7) << type.name;
    EXPECT_EQ(back.wall_time_ns, 1'700'000'000'123'456'789LL) << type.name;
  }
}

TEST(Cdr, BytesThatDoNotBeginWithAHeaderAreRefused) {
  Owned<datethin_TaskCancel> c;
  set_string(c->header.producer, "meta-mapper");
  const auto bytes = serialize(*c);
  datethin_Header h{};
  // Cut inside the Header (the strings' lengths, then the 8-byte numbers), a foreign encapsulation
  // and a string length that runs past the end.
  for (const std::size_t cut : {std::size_t{0}, std::size_t{4}, std::size_t{9}, std::size_t{30}}) {
    EXPECT_FALSE(read_header(std::span(bytes.data(), cut), h)) << "cut at " << cut;
  }
  auto foreign = bytes;
  foreign[1] = 0x07;
  EXPECT_FALSE(read_header(foreign, h));
  auto long_string = bytes;
  long_string[4] = 0xff;  // producer's length (little-endian) 255: more than string<64> holds
  EXPECT_FALSE(read_header(long_string, h));
}
