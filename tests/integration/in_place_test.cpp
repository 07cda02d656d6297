// CameraFrames taken in place (common/dds in_place.hpp): the pixels are borrowed from the received
// serialized form, and every field, pixels included, is what the wire carried. The reference is
// the same samples taken as bytes (RawReader, dds_takecdr) and deserialized the usual way, which
// copies; the two must serialize to the same bytes. Frames come from a writer in this process
// (pixel lengths that leave every amount of end padding) and from bunch-generator in its own
// process (1280x960 frames arriving in fragments over loopback).
#include "datethin/dds/in_place.hpp"
#include "datethin/dds/endpoint.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/waitset.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

struct Taken {
  std::vector<dds::Owned<datethin_CameraFrame>> in_place;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::vector<std::uint8_t>>
      wire_bytes;  // by bunch, frame
};

// Takes `n` frames from both readers (or what came within `timeout`).
Taken take_both(const dds::Participant& participant,
                const dds::Reader<datethin_CameraFrame>& frames, const dds::RawReader& raw,
                std::size_t n, std::chrono::seconds timeout) {
  Taken out;
  dds::WaitSet ws(participant.handle());
  const dds::ReadCondition a(frames.handle());
  const dds::ReadCondition b(raw.handle());
  ws.attach(a.handle(), 1);
  ws.attach(b.handle(), 2);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while ((out.in_place.size() < n || out.wire_bytes.size() < n) &&
         std::chrono::steady_clock::now() < deadline) {
    (void)ws.wait(100ms);
    for (auto& s : frames.take(4)) {
      if (s.valid()) out.in_place.push_back(std::move(s.data));  // moved out: the form goes along
    }
    for (auto& s : raw.take(4)) {
      dds::Owned<datethin_CameraFrame> copy;
      EXPECT_TRUE(raw.topic().deserialize(s.bytes, copy.get()));
      out.wire_bytes[{copy->bunch_id, copy->frame_sequence}] = dds::serialize(*copy);
    }
  }
  return out;
}

void expect_as_on_the_wire(const Taken& taken, std::size_t n) {
  ASSERT_EQ(taken.in_place.size(), n);
  for (const auto& f : taken.in_place) {
    SCOPED_TRACE("bunch " + std::to_string(f->bunch_id) + " frame " +
                 std::to_string(f->frame_sequence) + ", " + std::to_string(f->pixels._length) +
                 " pixel bytes");
    EXPECT_TRUE(f.borrows());
    EXPECT_FALSE(f->pixels._release);  // never freed with the sample
    const auto wire = taken.wire_bytes.find({f->bunch_id, f->frame_sequence});
    ASSERT_NE(wire, taken.wire_bytes.end());
    EXPECT_EQ(dds::serialize(*f), wire->second);
  }
}

}  // namespace

TEST(InPlaceFrames, CameraFrameLendsItsPixels) {
  EXPECT_TRUE(dds::camera_frames_borrow_pixels());
}

TEST(InPlaceFrames, EveryFieldIsWhatTheWriterWroteWhateverThePadding) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  const dds::Reader<datethin_CameraFrame> frames(participant);
  const dds::RawReader raw(participant, *dds::find_topic_type("CameraFrame"));
  const dds::Participant other(domain.id());
  const dds::Writer<datethin_CameraFrame> writer(other);
  ASSERT_TRUE(writer.wait_for_matched(2, 20s));
  // Lengths 0..7 leave each of the four end paddings; 3686400 is a 1280x960 bgr8 frame.
  const std::vector<std::size_t> lengths{0, 1, 2, 3, 4, 5, 6, 7, 1001, 3686400};
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    dds::Owned<datethin_CameraFrame> f;
    dds::set_string(f->header.producer, "in-place-test");
    dds::set_string(f->header.instance, std::string(i, 'x'));  // the strings move every later field
    f->header.sequence_number = 100 + i;
    f->header.source_time_ns = -static_cast<std::int64_t>(i);
    dds::set_string(f->camera_id, "cam-" + std::to_string(i % 3));
    f->frame_sequence = i + 1;
    f->bunch_id = 7000 + i;
    f->context.whorl = datethin_WHORL_2;
    f->context.epoch = datethin_EPOCH_3;
    dds::set_string(f->context.tree_label, std::string(i % 5, 't'));
    f->width_px = static_cast<std::uint32_t>(i);
    f->height_px = 960;
    f->encoding = datethin_ENCODING_BGR8;
    f->intrinsics.fx_px = 1000.5 + static_cast<double>(i);
    f->intrinsics.distortion[4] = -0.25;
    f->camera_pose.orientation.w = 1.0;
    f->camera_pose.position_m.z = 1.25;
    const auto pixels = dds::allocate(f->pixels, lengths[i]);
    for (std::size_t k = 0; k < pixels.size(); ++k)
      pixels[k] = static_cast<std::uint8_t>((k * 131 + i) & 0xFF);
    writer.write(*f);
  }
  expect_as_on_the_wire(take_both(participant, frames, raw, lengths.size(), 30s), lengths.size());

  // An instance-state notification has no serialized sample to lend: its key comes as dds_take
  // gives it (an untyped key form once crashed the take here).
  dds::Owned<datethin_CameraFrame> key;
  dds::set_string(key->camera_id, "cam-1");
  ASSERT_EQ(dds_dispose(writer.handle(), key.get()), DDS_RETCODE_OK);
  dds::WaitSet ws(participant.handle());
  const dds::ReadCondition any(frames.handle());
  ws.attach(any.handle(), 1);
  std::vector<std::string> disposed;
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (disposed.empty() && std::chrono::steady_clock::now() < deadline) {
    (void)ws.wait(100ms);
    for (const auto& s : frames.take(4)) {
      if (!s.valid()) disposed.emplace_back(dds::get_string(s.data->camera_id));
    }
  }
  EXPECT_EQ(disposed, std::vector<std::string>{"cam-1"});
}

TEST(InPlaceFrames, FramesFromAnotherProcessArriveWhole) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  const dds::Reader<datethin_CameraFrame> frames(participant);
  const dds::RawReader raw(participant, *dds::find_topic_type("CameraFrame"));
  const dds::Reader<datethin_SonarReading> sonar(participant);  // what --wait-matched waits for
  const dds::Reader<datethin_BunchTruth> truth(participant);
  // Two readers of CameraFrame in this participant; one each of the others.
  Process gen(bin_path("bunch-generator"),
              {"--count", "3", "--rate", "20", "--seed", "11", "--width", "1280", "--height", "960",
               "--wait-matched", "1", "--outcome-timeout", "60"},
              domain.id());
  const Taken taken = take_both(participant, frames, raw, 3, 60s);
  expect_as_on_the_wire(taken, 3);
  for (const auto& f : taken.in_place) EXPECT_EQ(f->pixels._length, 1280U * 960U * 3U);
  EXPECT_TRUE(gen.running() || gen.stderr_text().empty()) << gen.stderr_text();
}
