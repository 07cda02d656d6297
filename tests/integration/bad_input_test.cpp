// Bad input on every input topic (issue 9 item 1), one test per topic: the consuming service runs
// alone in its own domain; a table of bad samples goes in one at a time (undecodable and truncated
// frames, sizes that do not match the bytes, unknown encodings and enums, NaN and infinity in every
// double field, out-of-range values, goals outside the workspace, oversized contents, stale and
// duplicated revisions). Each must be refused with a reason that names the problem (read from the
// service's log, one line per refusal), counted in ServiceStatus (rejected grows by exactly the
// number sent; stale and duplicates also under their own counter), and the next good sample must
// give the normal output. The service is still running at the end and stops with exit code 0.
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "fusion_scene.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// Writes an out-of-range raw value into an IDL enum field (what a foreign writer can send).
template <class E>
void set_raw(E& field, std::uint32_t raw) {
  static_assert(sizeof(E) == sizeof raw);
  std::memcpy(&field, &raw, sizeof raw);
}

// The end of every test: ServiceStatus of `service` says exactly `rejected` refusals, the last
// naming `last_reason`, and the named counters hold their values; the service still runs and
// stops cleanly.
void expect_status_and_clean_stop(
    Process& service, Probe<datethin_ServiceStatus>& status, const std::string& name,
    std::uint64_t rejected, const std::string& last_reason,
    const std::vector<std::pair<std::string, std::uint64_t>>& counters = {}) {
  const auto st = wait_status(status, name, [&](const datethin_ServiceStatus& s) {
    bool all = s.rejected >= rejected;
    for (const auto& [c, v] : counters) all = all && counter(s, c) >= v;
    return all;
  });
  ASSERT_TRUE(st.has_value()) << name << ": no ServiceStatus with " << rejected << " rejected\n"
                              << service.stderr_text();
  EXPECT_EQ((*st)->rejected, rejected);
  EXPECT_NE(std::string(dds::get_string((*st)->last_error)).find(last_reason), std::string::npos)
      << dds::get_string((*st)->last_error);
  for (const auto& [c, v] : counters) EXPECT_EQ(counter(**st, c), v) << c;
  EXPECT_TRUE(service.running()) << service.stderr_text();
  const ExitStatus stopped = service.stop();
  EXPECT_TRUE(stopped.exited);
  EXPECT_EQ(stopped.code, 0) << service.stderr_text();
}

// The refusals logged so far for `topic` and one more, whose reason must name `fragment`.
void expect_one_more_rejection(const Process& service, const char* topic, std::size_t& count,
                               const std::string& fragment) {
  ASSERT_TRUE(wait_rejections(service, topic, ++count))
      << topic << ": no refusal naming " << fragment;
  const auto reasons = rejected_reasons(service, topic);
  ASSERT_EQ(reasons.size(), count);
  EXPECT_NE(reasons.back().find(fragment), std::string::npos) << reasons.back();
}

// A straight, smooth thinning trajectory from the arm's home tool position to `goal` in `motion_s`
// (waypoints every 10 ms, then 0.3 s at rest on the goal), owning its waypoint storage.
struct TrajectorySample {
  std::vector<datethin_Waypoint> waypoints;
  std::vector<double> weights{0.0, 0.0, 0.0};
  datethin_Trajectory t{};

  TrajectorySample(std::uint64_t task_id, datethin_Vector3 goal, double motion_s = 1.0) {
    const datethin_Vector3 home{0.785, 0.0, 1.08};
    const double dt = 0.01;
    const int steps = static_cast<int>(std::lround(motion_s / dt));
    for (int i = 0; i <= steps + 30; ++i) {
      const double u = std::min(1.0, static_cast<double>(i) / steps);
      const double s = u * u * (3.0 - 2.0 * u);  // smoothstep: at rest at both ends
      datethin_Waypoint w{};
      w.t_s = i * dt;
      w.position_m = {home.x + s * (goal.x - home.x), home.y + s * (goal.y - home.y),
                      home.z + s * (goal.z - home.z)};
      w.tool_orientation = {1.0, 0.0, 0.0, 0.0};
      waypoints.push_back(w);
    }
    t.task_id = task_id;
    t.revision = 1;
    t.kind = datethin_TASK_THINNING;
    t.dt_s = dt;
    t.goal_m = goal;
    t.remaining_length_cm = kRemainingLengthCm;
    dds::set_string(t.dmp.formulation, "hoffmann2009");
    t.dmp.alpha_z = 25.0;
    t.dmp.beta_z = 6.25;
    t.dmp.alpha_x = 4.0;
    t.dmp.tau_s = motion_s;
    t.dmp.basis_count = 1;
    t.dmp.start_m = home;
    t.dmp.goal_m = goal;
    dds::borrow(t.dmp.weights, weights.data(), weights.size());
    dds::borrow(t.waypoints, waypoints.data(), waypoints.size());
  }
  TrajectorySample(const TrajectorySample&) = delete;
  TrajectorySample& operator=(const TrajectorySample&) = delete;
};

// arm-sim alone at 10x, with the probes its tests talk through.
struct LoneArm {
  DomainLease domain;
  dds::Participant participant{domain.id()};
  Probe<datethin_ServiceStatus> status{participant};
  Probe<datethin_TaskOutcome> outcomes{participant};
  dds::Writer<datethin_Trajectory> trajectories{participant};
  Process arm{bin_path("arm-sim"), {"--rate-factor", "10"}, domain.id()};

  // True once the arm has matched `writer` (its reader is up).
  template <class W>
  bool matched(const W& writer) {
    return writer.wait_for_matched(1, 20s);
  }
  std::optional<dds::Owned<datethin_TaskOutcome>> outcome_of(std::uint64_t task_id) {
    auto got = outcomes.collect(
        [&](const auto& v) {
          return std::any_of(v.begin(), v.end(),
                             [&](const auto& o) { return o->task_id == task_id; });
        },
        30s);
    for (auto& o : got) {
      if (o->task_id == task_id) return std::move(o);
    }
    return std::nullopt;
  }
};

// A BunchTruth of one bottom-cluster spikelet with a fruitlet on each side of the cut of a
// trajectory to kGoalA, owning its sequences (as motion_services_test scores it).
struct TruthSample {
  std::vector<datethin_Fruitlet> fruitlets;
  std::vector<datethin_Spikelet> spikelets;
  datethin_BunchTruth t{};

  explicit TruthSample(std::uint64_t bunch_id) {
    const datethin_Vector3 b{kGoalA.x, kGoalA.y, kGoalA.z + kRemainingLengthCm * 0.01};
    fruitlets = {{{b.x, b.y, b.z - 0.05}, 0.01}, {{b.x, b.y, b.z - 0.25}, 0.01}};
    spikelets.resize(1);
    spikelets[0].cluster = 0;
    spikelets[0].length_m = 0.3;
    dds::borrow(spikelets[0].fruitlets, fruitlets.data(), fruitlets.size());
    t.header.source_time_ns = 1'000'000'000;
    t.bunch_id = bunch_id;
    t.seed = 7;
    t.whorl = datethin_WHORL_1;
    t.epoch = datethin_EPOCH_1;
    t.fruitlet_load = 2;
    t.remaining_length_cm = 14.0;
    t.target_fruitlets_per_spikelet = 12;
    t.target_fruits_left = 1;
    t.bundling_point_m = b;
    t.bunch_pose.position_m = b;
    t.bunch_pose.orientation = {1.0, 0.0, 0.0, 0.0};
    t.sway.pivot_m = {b.x, b.y, b.z + 0.4};
    t.sway.axis = {1.0, 0.0, 0.0};
    t.sway.period_s = 6.0;
    dds::borrow(t.spikelets, spikelets.data(), spikelets.size());
  }
  TruthSample(const TruthSample&) = delete;
  TruthSample& operator=(const TruthSample&) = delete;
};

std::shared_ptr<std::vector<std::uint8_t>> encoded(const cv::Mat& image, const char* ext) {
  auto out = std::make_shared<std::vector<std::uint8_t>>();
  cv::imencode(ext, image, *out);
  return out;
}

// Borrows `bytes` (kept alive by the case) as the frame's pixels.
void use_pixels(datethin_CameraFrame& f, const std::shared_ptr<std::vector<std::uint8_t>>& bytes) {
  dds::borrow(f.pixels, bytes->data(), bytes->size());
}

// sensor-fusion alone in a leased domain, with the test's frame and sonar writers and its
// TaskParameters and ServiceStatus probes (the CameraFrame and SonarReading tests).
struct FusionUnderTest {
  DomainLease domain;
  const dds::Participant participant{domain.id()};
  dds::Writer<datethin_CameraFrame> frames{participant};
  dds::Writer<datethin_SonarReading> sonars{participant};
  Probe<datethin_TaskParameters> parameters{participant};
  Probe<datethin_ServiceStatus> status{participant};
  Process fusion{bin_path("sensor-fusion"), {}, domain.id()};

  void wait_until_matched() {
    ASSERT_TRUE(frames.wait_for_matched(1, 20s)) << fusion.stderr_text();
    ASSERT_TRUE(sonars.wait_for_matched(1, 20s));
    ASSERT_TRUE(parameters.reader().wait_for_matched(1, 20s));
  }
  auto endpoints() { return std::tie(frames, sonars, parameters, status, fusion); }
};

}  // namespace

TEST(BadInput, CameraFrame) {
  FusionUnderTest rig;
  ASSERT_NO_FATAL_FAILURE(rig.wait_until_matched());
  auto [frames, sonars, parameters, status, fusion] = rig.endpoints();  // references into rig

  const Scene scene(11);
  std::vector<std::uint8_t> good = bytes_of(scene.image);
  const auto png = encoded(scene.image, ".png");
  const auto jpeg = encoded(scene.image, ".jpg");
  const auto half_png = std::make_shared<std::vector<std::uint8_t>>(
      png->begin(), png->begin() + static_cast<long>(png->size() / 2));
  const auto half_jpeg = std::make_shared<std::vector<std::uint8_t>>(
      jpeg->begin(), jpeg->begin() + static_cast<long>(jpeg->size() / 2));
  const auto garbage = std::make_shared<std::vector<std::uint8_t>>(4096, 0x5A);
  const auto png_signature_only =
      std::make_shared<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{
          0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R'});
  const auto truncated =
      std::make_shared<std::vector<std::uint8_t>>(good.begin(), good.end() - 1000);

  using Case = BadCase<datethin_CameraFrame>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown encoding", "unknown encoding 7", [](auto& f) { set_raw(f.encoding, 7); }},
      {"unknown whorl", "context.whorl 9 is not a Whorl",
       [](auto& f) { set_raw(f.context.whorl, 9); }},
      {"unknown epoch", "context.epoch 9 is not an Epoch",
       [](auto& f) { set_raw(f.context.epoch, 9); }},
  };
  std::vector<Case> cases{
      {"png bytes that are not a PNG", "does not start with a png signature",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, garbage);
       }},
      {"a PNG signature and nothing else", "png frame does not decode",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, png_signature_only);
       }},
      {"a PNG cut in half", "png frame does not decode",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_PNG;
         use_pixels(f, half_png);
       }},
      {"a JPEG cut in half", "jpeg frame is truncated",
       [&](auto& f) {
         f.encoding = datethin_ENCODING_JPEG;
         use_pixels(f, half_jpeg);
       }},
      {"bgr8 bytes 1000 short", "needs 921600 bytes, got 920600",
       [&](auto& f) { use_pixels(f, truncated); }},
      {"height one row less than the bytes", "needs 919680 bytes, got 921600",
       [](auto& f) { f.height_px = 479; }},
      {"bgr8 bytes labelled mono8", "mono8 frame 640x480 needs 307200 bytes",
       [](auto& f) { f.encoding = datethin_ENCODING_MONO8; }},
      {"oversized: wider than max_width_px", "impossible frame size 5000x480",
       [](auto& f) { f.width_px = 5000; }},
      {"zero width", "impossible frame size 0x480", [](auto& f) { f.width_px = 0; }},
      {"focal length below a pixel", "focal length must be > 1 px",
       [](auto& f) { f.intrinsics.fx_px = 0.5; }},
      {"principal point far outside", "principal point", [](auto& f) { f.intrinsics.cx_px = 1e5; }},
      {"camera orientation not a unit quaternion",
       "camera_pose.orientation is not a unit quaternion",
       [](auto& f) {
         f.camera_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"camera 100 m from the robot", "camera_pose.position_m distance from the base",
       [](auto& f) {
         f.camera_pose.position_m = {100.0, 0.0, 1.2};
       }},
  };
  {
    dds::Owned<datethin_CameraFrame> sample;
    fill_frame(*sample, scene, 1, 1, good);
    auto numeric = non_finite_cases(*sample);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  // Every bad frame is its own bunch and camera: a new instance, so none replaces another unread.
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_CameraFrame>(
      fusion, "CameraFrame", cases,
      [&, &frames = frames](const Case& c) {
        dds::Owned<datethin_CameraFrame> f;
        fill_frame(*f, scene, ++next_id, 1, good);
        dds::set_string(f->camera_id, "cam-" + std::to_string(next_id));
        c.spoil(*f);
        frames.write(*f);
      },
      unsendable);

  // The next good frame (with its sonar reading) gives TaskParameters.
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene, 7, runtime::wall_now_ns());
  sonars.write(*sonar);
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene, 7, 1, good);
  frames.write(*frame);
  auto got = parameters.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << fusion.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_EQ(got[0]->revision, 1U);

  // The same frame again, then one captured before it: ignored, counted, no new revision.
  std::size_t refusals = rejected_reasons(fusion, "CameraFrame").size();
  frames.write(*frame);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(fusion, "CameraFrame", refusals, "duplicate frame for task 7"));
  frame->header.source_time_ns -= 1'000'000;
  frames.write(*frame);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(fusion, "CameraFrame", refusals, "stale frame for task 7"));
  EXPECT_TRUE(parameters.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(fusion, status, "sensor-fusion", sent + 2, "stale frame",
                                   {{"duplicate_frames", 1}, {"stale_frames", 1}}));
}

TEST(BadInput, SonarReading) {
  FusionUnderTest rig;
  ASSERT_NO_FATAL_FAILURE(rig.wait_until_matched());
  auto [frames, sonars, parameters, status, fusion] = rig.endpoints();  // references into rig

  const Scene scene(12);
  using Case = BadCase<datethin_SonarReading>;
  std::vector<Case> cases{
      {"zero range", "range_m = 0 must be positive", [](auto& r) { r.range_m = 0.0; }},
      {"negative range", "range_m = -1 must be positive", [](auto& r) { r.range_m = -1.0; }},
      {"range beyond the sonar", "range_m = 100 is outside [0, 50]",
       [](auto& r) { r.range_m = 100.0; }},
      {"negative fruitlet load", "fruitlet_load_estimate = -1 is outside",
       [](auto& r) { r.fruitlet_load_estimate = -1.0; }},
      {"impossible fruitlet load", "fruitlet_load_estimate = 1e+07 is outside",
       [](auto& r) { r.fruitlet_load_estimate = 1e7; }},
      {"error fraction above 1", "fruitlet_load_error_fraction = 2 is outside [0, 1]",
       [](auto& r) { r.fruitlet_load_error_fraction = 2.0; }},
      {"sensor 100 m from the robot", "sensor_pose.position_m distance from the base",
       [](auto& r) {
         r.sensor_pose.position_m = {100.0, 0.0, 1.2};
       }},
      {"sensor orientation not a unit quaternion",
       "sensor_pose.orientation is not a unit quaternion",
       [](auto& r) {
         r.sensor_pose.orientation = {0.0, 0.0, 0.0, 0.0};
       }},
  };
  {
    dds::Owned<datethin_SonarReading> sample;
    fill_sonar(*sample, scene, 1, 1);
    auto numeric = non_finite_cases(*sample);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_SonarReading>(
      fusion, "SonarReading", cases, [&, &sonars = sonars](const Case& c) {
        dds::Owned<datethin_SonarReading> r;
        fill_sonar(*r, scene, ++next_id, runtime::wall_now_ns());
        dds::set_string(r->sensor_id, "sonar-" + std::to_string(next_id));
        c.spoil(*r);
        sonars.write(*r);
      });

  // A good reading, then the same reading again and an older one: the older ones are ignored,
  // counted.
  const std::int64_t t_ns = runtime::wall_now_ns();
  dds::Owned<datethin_SonarReading> sonar;
  fill_sonar(*sonar, scene, 7, t_ns);
  sonars.write(*sonar);
  std::size_t refusals = rejected_reasons(fusion, "SonarReading").size();
  sonars.write(*sonar);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(fusion, "SonarReading", refusals,
                                                    "duplicate SonarReading for bunch 7"));
  sonar->header.source_time_ns = t_ns - 1'000'000;
  sonar->range_m = 3.0;  // would move the bundling point if it were taken
  sonars.write(*sonar);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(fusion, "SonarReading", refusals,
                                                    "stale SonarReading for bunch 7"));

  // The frame pairs with the good reading.
  std::vector<std::uint8_t> bytes = bytes_of(scene.image);
  dds::Owned<datethin_CameraFrame> frame;
  fill_frame(*frame, scene, 7, 1, bytes);
  frames.write(*frame);
  auto got = parameters.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << fusion.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_DOUBLE_EQ(got[0]->range_m, scene.range_m);
  EXPECT_DOUBLE_EQ(got[0]->fruitlet_load, 4321.0);
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(fusion, status, "sensor-fusion", sent + 2, "stale SonarReading",
                                   {{"duplicate_sonar", 1}, {"stale_sonar", 1}}));
}

TEST(BadInput, TaskParameters) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_TaskParameters> tasks(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_ServiceStatus> status(participant);
  // The shipped models: one per whorl x epoch, so only an unknown whorl or epoch has no model.
  Process mapper(bin_path("meta-mapper"), {"--models", source_path("models")}, domain.id());
  ASSERT_TRUE(tasks.writer().wait_for_matched(1, 20s)) << mapper.stderr_text();
  ASSERT_TRUE(meta.reader().wait_for_matched(1, 20s));

  // Inside the shipped 1st whorl / 1st epoch model's training ranges.
  const auto task = [](std::uint64_t id, std::uint32_t revision) {
    auto t = thinning_task(id, revision);
    t->fruitlet_load = 5000;
    t->spikelet_length_cm = 95;
    t->spikelet_width_cm = 38;
    t->spikelet_angle_deg = 3;
    return t;
  };
  using Case = BadCase<datethin_TaskParameters>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "kind 9 is not a TaskKind", [](auto& t) { set_raw(t.kind, 9); }},
      {"unknown whorl", "whorl 9 is not a Whorl", [](auto& t) { set_raw(t.whorl, 9); }},
      {"unknown epoch", "epoch 7 is not an Epoch", [](auto& t) { set_raw(t.epoch, 7); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& t) { t.task_id = 0; }},
      {"a throw as TaskParameters", "TaskParameters of kind TASK_THROWING",
       [](auto& t) { t.kind = datethin_TASK_THROWING; }},
      {"whorl not given", "whorl/epoch unknown", [](auto& t) { t.whorl = datethin_WHORL_UNKNOWN; }},
      {"negative fruitlet load", "fruitlet_load = -1 is outside",
       [](auto& t) { t.fruitlet_load = -1; }},
      {"impossible fruitlet load", "fruitlet_load = 1e+07 is outside",
       [](auto& t) { t.fruitlet_load = 1e7; }},
      {"zero spikelet length", "spikelet_length_cm = 0 must be positive",
       [](auto& t) { t.spikelet_length_cm = 0; }},
      {"spikelet length 100 m", "spikelet_length_cm = 10000 is outside",
       [](auto& t) { t.spikelet_length_cm = 1e4; }},
      {"negative spikelet width", "spikelet_width_cm = -1 is outside",
       [](auto& t) { t.spikelet_width_cm = -1; }},
      {"spikelet width 100 m", "spikelet_width_cm = 10000 is outside",
       [](auto& t) { t.spikelet_width_cm = 1e4; }},
      {"angle above 90", "spikelet_angle_deg = 90.5 is outside (-90, 90]",
       [](auto& t) { t.spikelet_angle_deg = 90.5; }},
      {"angle -90 (excluded)", "spikelet_angle_deg = -90 is outside (-90, 90]",
       [](auto& t) { t.spikelet_angle_deg = -90; }},
      {"bundling point 1 km away", "bundling_point_m distance from the base",
       [](auto& t) {
         t.bundling_point_m = {1000.0, 0.0, 1.0};
       }},
      {"camera orientation not a unit quaternion",
       "camera_pose.orientation is not a unit quaternion",
       [](auto& t) {
         t.camera_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"zero range", "range_m = 0 must be positive", [](auto& t) { t.range_m = 0; }},
      {"negative first-fruitlet distance", "first_fruitlet_distance_cm = -1 is outside",
       [](auto& t) { t.first_fruitlet_distance_cm = -1; }},
      {"first-fruitlet distance 10 m", "first_fruitlet_distance_cm = 1000 is outside",
       [](auto& t) { t.first_fruitlet_distance_cm = 1000; }},
      {"first-fruitlet distance NaN", "first_fruitlet_distance_cm is not finite",
       [](auto& t) { t.first_fruitlet_distance_cm = std::numeric_limits<double>::quiet_NaN(); }},
      {"unknown quality bit", "quality_flags has unknown bits 0x80",
       [](auto& t) { t.quality_flags = 128; }},
      {"untrusted quality", "QUALITY_NO_SONAR",
       [](auto& t) { t.quality_flags = datethin_QUALITY_NO_SONAR; }},
      {"axis above the horizontal",
       "spikelets' axis points above the horizontal (QUALITY_AXIS_ABOVE_HORIZONTAL)",
       [](auto& t) { t.quality_flags = datethin_QUALITY_AXIS_ABOVE_HORIZONTAL; }},
  };
  auto numeric = non_finite_cases(*task(1, 1));
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_TaskParameters>(
      mapper, "TaskParameters", cases,
      [&](const Case& c) {
        auto t = task(++next_id, 1);
        c.spoil(*t);
        tasks.writer().write(*t);
      },
      unsendable);

  // The next good task is mapped; then the same revision again and an older one are counted.
  auto good = task(7, 2);
  tasks.writer().write(*good);
  auto got = meta.collect_n(1, 10s);
  ASSERT_EQ(got.size(), 1U) << mapper.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_GT(got[0]->remaining_length_cm, 0.0);
  std::size_t refusals = rejected_reasons(mapper, "TaskParameters").size();
  tasks.writer().write(*good);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(mapper, "TaskParameters", refusals,
                                                    "duplicate revision 2 of task 7"));
  auto older = task(7, 1);
  tasks.writer().write(*older);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(mapper, "TaskParameters", refusals, "stale revision 1 of task 7"));
  EXPECT_TRUE(meta.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(mapper, status, "meta-mapper", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
}

TEST(BadInput, ThrowRequest) {
  DomainLease domain;
  const auto dir =
      fs::temp_directory_path() / "datethin-bad-input" / ("throw-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "models");
  write_throw_dataset(dir / "throws.csv", 200);
  std::string err;
  const ExitStatus trained =
      run_to_end(bin_path("datethin-learn"),
                 {"train", "--data", (dir / "throws.csv").string(), "--inputs", "r,alpha",
                  "--outputs", "beta,h,R", "--out", (dir / "models" / "throwing.json").string(),
                  "--method", "kernel-ridge"},
                 std::nullopt, 60s, nullptr, &err);
  ASSERT_EQ(trained.code, 0) << err;

  const dds::Participant participant(domain.id());
  Probe<datethin_ThrowRequest> throws(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process mapper(bin_path("meta-mapper"), {"--models", (dir / "models").string()}, domain.id());
  ASSERT_TRUE(throws.writer().wait_for_matched(1, 20s)) << mapper.stderr_text();
  ASSERT_TRUE(meta.reader().wait_for_matched(1, 20s));

  const auto request = [](std::uint64_t id, std::uint32_t revision) {
    datethin_ThrowRequest r{};
    r.task_id = id;
    r.revision = revision;
    r.landing_radius_m = 2.0;
    r.landing_angle_deg = 10.0;
    r.flight_model = datethin_FLIGHT_BALLISTIC;
    return r;
  };
  using Case = BadCase<datethin_ThrowRequest>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown flight model", "flight_model 5 is not a FlightModel",
       [](auto& r) { set_raw(r.flight_model, 5); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& r) { r.task_id = 0; }},
      {"zero radius", "landing_radius_m = 0 must be positive",
       [](auto& r) { r.landing_radius_m = 0; }},
      {"radius 1 km", "landing_radius_m = 1000 is outside",
       [](auto& r) { r.landing_radius_m = 1000; }},
      {"angle 400 deg", "landing_angle_deg = 400 is outside [-180, 180]",
       [](auto& r) { r.landing_angle_deg = 400; }},
  };
  auto base = request(1, 1);
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_ThrowRequest>(
      mapper, "ThrowRequest", cases,
      [&](const Case& c) {
        auto r = request(++next_id, 1);
        c.spoil(r);
        throws.writer().write(r);
      },
      unsendable);

  auto good = request(7, 2);
  throws.writer().write(good);
  auto got = meta.collect_n(1, 10s);
  ASSERT_EQ(got.size(), 1U) << mapper.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_EQ(got[0]->kind, datethin_TASK_THROWING);
  std::size_t refusals = rejected_reasons(mapper, "ThrowRequest").size();
  throws.writer().write(good);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(mapper, "ThrowRequest", refusals,
                                                    "duplicate revision 2 of task 7"));
  auto older = request(7, 1);
  throws.writer().write(older);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(mapper, "ThrowRequest", refusals, "stale revision 1 of task 7"));
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(mapper, status, "meta-mapper", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
  fs::remove_all(dir);
}

TEST(BadInput, MetaParameters) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_Trajectory> trajectories(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  ASSERT_TRUE(meta.writer().wait_for_matched(1, 20s)) << planner.stderr_text();
  ASSERT_TRUE(trajectories.reader().wait_for_matched(1, 20s));

  const auto throwing = [](datethin_MetaParameters& m) {
    m.kind = datethin_TASK_THROWING;
    m.throw_angle_deg = 18.0;
    m.throw_height_m = 0.6;
    m.throw_radius_m = 0.95;
    m.duration_s = 5.0;
  };
  using Case = BadCase<datethin_MetaParameters>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "unknown task kind 9", [](auto& m) { set_raw(m.kind, 9); }},
      {"unknown flight model", "flight_model 9 is not a FlightModel",
       [](auto& m) { set_raw(m.flight_model, 9); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& m) { m.task_id = 0; }},
      {"duration 100 s", "duration_s 100.000 s outside", [](auto& m) { m.duration_s = 100; }},
      {"negative duration", "duration_s -1.000 s outside", [](auto& m) { m.duration_s = -1; }},
      {"negative remaining length", "remaining_length_cm -1.00 outside",
       [](auto& m) { m.remaining_length_cm = -1; }},
      {"remaining length 10 m", "remaining_length_cm 1000.00 outside",
       [](auto& m) { m.remaining_length_cm = 1000; }},
      {"cut direction not a unit vector", "cut_direction is not a unit vector",
       [](auto& m) {
         m.cut_direction = {0, 0, -2};
       }},
      {"goal off bundling point + L * direction", "goal_m is 0.1000 m from bundling_point_m",
       [](auto& m) { m.goal_m.x += 0.1; }},
      {"thinning goal outside the workspace", "workspace",
       [](auto& m) {
         m = thinning_meta(m.task_id, {3.0, 0.0, 1.0});
       }},
      {"throw radius 0", "throw_radius_m 0.000 must be > 0",
       [&](auto& m) {
         throwing(m);
         m.throw_radius_m = 0;
       }},
      {"throw end point outside the workspace", "workspace",
       [&](auto& m) {
         throwing(m);
         m.throw_radius_m = 5;
       }},
  };
  auto base = thinning_meta(1, kGoalA);
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_MetaParameters>(
      planner, "MetaParameters", cases,
      [&](const Case& c) {
        auto m = thinning_meta(++next_id, kGoalA);
        c.spoil(m);
        meta.writer().write(m);
      },
      unsendable);

  auto good = thinning_meta(7, kGoalA);
  good.revision = 2;
  meta.writer().write(good);
  auto got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_EQ(got[0]->task_id, 7U);
  EXPECT_GT(got[0]->waypoints._length, 10U);
  std::size_t refusals = rejected_reasons(planner, "MetaParameters").size();
  meta.writer().write(good);
  ASSERT_NO_FATAL_FAILURE(expect_one_more_rejection(planner, "MetaParameters", refusals,
                                                    "duplicate revision 2 of task 7"));
  good.revision = 1;
  meta.writer().write(good);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(planner, "MetaParameters", refusals, "stale revision 1 of task 7"));
  EXPECT_TRUE(trajectories.collect([](const auto&) { return false; }, 300ms).empty());
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(planner, status, "tdmp-planner", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
}

TEST(BadInput, ArmState) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  dds::Writer<datethin_ArmState> arm(participant);
  Probe<datethin_MetaParameters> meta(participant);
  Probe<datethin_Trajectory> trajectories(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process planner(bin_path("tdmp-planner"), {}, domain.id());
  ASSERT_TRUE(arm.wait_for_matched(1, 20s)) << planner.stderr_text();
  ASSERT_TRUE(meta.writer().wait_for_matched(1, 20s));
  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s));
  ASSERT_TRUE(trajectories.reader().wait_for_matched(1, 20s));

  const auto state = [](const char* arm_id, datethin_Vector3 tool) {
    datethin_ArmState s{};
    dds::set_string(s.arm_id, arm_id);
    s.tool_pose.position_m = tool;
    s.tool_pose.orientation = {1.0, 0.0, 0.0, 0.0};
    s.mode = datethin_ARM_IDLE;
    return s;
  };
  // The planner starts a new task where the arm's tool is (after the refusals below: still there).
  const datethin_Vector3 first_tool{0.80, 0.05, 1.15};
  const auto first = state("arm-1", first_tool);
  // ArmState is best effort: a sample written as the planner's reader is still matching may be
  // lost, so the first state is repeated until the planner has one.
  bool first_taken = false;
  for (int attempt = 0; attempt < 15 && !first_taken; ++attempt) {
    arm.write(first);
    first_taken = wait_status(
                      status, "tdmp-planner", [](const auto& s) { return s.received >= 1; }, 1500ms)
                      .has_value();
  }
  ASSERT_TRUE(first_taken) << planner.stderr_text();

  using Case = BadCase<datethin_ArmState>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown mode", "mode 9 is not an ArmMode", [](auto& s) { set_raw(s.mode, 9); }},
  };
  std::vector<Case> cases{
      {"joint beyond its limit", "joint_position_rad[1] = 10 is outside",
       [](auto& s) { s.joint_position_rad[1] = 10.0; }},
      {"joint speed 100 rad/s", "joint_velocity_rad_s[0] = 100 is outside",
       [](auto& s) { s.joint_velocity_rad_s[0] = 100.0; }},
      {"tool 100 m away", "tool_pose.position_m distance from the base",
       [](auto& s) {
         s.tool_pose.position_m = {100.0, 0.0, 1.0};
       }},
      {"tool beyond the arm's reach", "beyond the reach",
       [](auto& s) {
         s.tool_pose.position_m = {3.0, 0.0, 1.0};
       }},
      {"tool orientation not a unit quaternion", "tool_pose.orientation is not a unit quaternion",
       [](auto& s) {
         s.tool_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"tool speed 100 m/s", "tool_velocity_m_s speed",
       [](auto& s) {
         s.tool_velocity_m_s = {100.0, 0.0, 0.0};
       }},
      {"negative tracking error", "tracking_error_m = -1 is outside",
       [](auto& s) { s.tracking_error_m = -1.0; }},
  };
  auto base = state("arm-x", {0.785, 0.0, 1.08});
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  // Each bad state under its own arm id (ArmState is keep-last 1 per arm: none replaces another
  // unread).
  int next_arm = 100;
  const std::size_t sent = expect_each_rejected<datethin_ArmState>(
      planner, "ArmState", cases,
      [&](const Case& c) {
        auto s = state(("arm-" + std::to_string(++next_arm)).c_str(), {0.785, 0.0, 1.08});
        c.spoil(s);
        arm.write(s);
      },
      unsendable);

  // A task now starts where the good state put the tool: no bad state was taken.
  meta.writer().write(thinning_meta(7, kGoalA));
  auto got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_LT(distance(got[0]->waypoints._buffer[0].position_m, first_tool), 1e-9);
  // The task ends; the next good state is followed.
  dds::Owned<datethin_TaskOutcome> done;
  done->task_id = 7;
  done->revision = 1;
  done->status = datethin_STATUS_DONE;
  done->stage = datethin_STAGE_ARM;
  outcomes.writer().write(*done);
  const datethin_Vector3 next_tool{0.78, -0.05, 1.10};
  arm.write(state("arm-1", next_tool));
  // Received: the first state, the bad ones, task 7, its outcome and this state.
  ASSERT_TRUE(wait_status(status, "tdmp-planner", [&](const auto& s) {
    return s.received >= sent + 4;
  })) << planner.stderr_text();
  meta.writer().write(thinning_meta(8, kGoalB));
  got = trajectories.collect_n(1, 20s);
  ASSERT_EQ(got.size(), 1U) << planner.stderr_text();
  EXPECT_LT(distance(got[0]->waypoints._buffer[0].position_m, next_tool), 1e-9);
  // Each bad state came from an arm id that then went silent, so the planner's deadline notice
  // ("ArmState deadline missed") may be the last error instead of the last refusal; every
  // refusal's reason was checked in the log above.
  const auto last =
      wait_status(status, "tdmp-planner", [&](const auto& s) { return s.rejected >= sent; });
  ASSERT_TRUE(last.has_value());
  const std::string last_error(dds::get_string((*last)->last_error));
  EXPECT_TRUE(last_error.find("tracking_error_m") != std::string::npos ||
              last_error.find("ArmState deadline missed") != std::string::npos)
      << last_error;
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(planner, status, "tdmp-planner", sent, ""));
}

TEST(BadInput, TaskOutcome) {
  DomainLease domain;
  const dds::Participant participant(domain.id());
  Probe<datethin_BunchTruth> truths(participant);
  Probe<datethin_TaskOutcome> outcomes(participant);
  Probe<datethin_ServiceStatus> status(participant);
  Process generator(bin_path("bunch-generator"),
                    {"--count", "2", "--rate", "20", "--width", "320", "--height", "240",
                     "--outcome-timeout", "120"},
                    domain.id());
  ASSERT_TRUE(outcomes.writer().wait_for_matched(1, 20s)) << generator.stderr_text();
  ASSERT_EQ(truths.collect_n(2, 20s).size(), 2U) << generator.stderr_text();

  const auto outcome = [](std::uint64_t task_id) {
    datethin_TaskOutcome o{};
    o.header.wall_time_ns = runtime::wall_now_ns();
    o.task_id = task_id;
    o.bunch_id = task_id;
    o.kind = datethin_TASK_THINNING;
    o.status = datethin_STATUS_DONE;
    o.stage = datethin_STAGE_ARM;
    o.fruits_left = 3;
    o.fruits_target = 3;
    return o;
  };
  // Every bad outcome is for bunch 1, which is waiting: were one taken, the good one below would
  // count as a duplicate.
  using Case = BadCase<datethin_TaskOutcome>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown status", "status 9 is not a TaskStatus", [](auto& o) { set_raw(o.status, 9); }},
      {"unknown stage", "stage 42 is not a Stage", [](auto& o) { set_raw(o.stage, 42); }},
      {"unknown kind", "kind 7 is not a TaskKind", [](auto& o) { set_raw(o.kind, 7); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id is 0", [](auto& o) { o.task_id = 0; }},
      {"another bunch's id", "bunch_id 5 differs from task_id 1", [](auto& o) { o.bunch_id = 5; }},
      {"negative duration", "duration_s = -1 is outside", [](auto& o) { o.duration_s = -1; }},
      {"negative movement error", "movement_error_m = -1 is outside",
       [](auto& o) { o.movement_error_m = -1; }},
      {"negative tracking error", "tracking_error_max_m = -1 is outside",
       [](auto& o) { o.tracking_error_max_m = -1; }},
      {"fruits left below -1", "fruits_left = -2 is outside", [](auto& o) { o.fruits_left = -2; }},
      {"fruits target below -1", "fruits_target = -5 is outside",
       [](auto& o) { o.fruits_target = -5; }},
  };
  auto base = outcome(1);
  auto numeric = non_finite_cases(base);
  cases.insert(cases.end(), numeric.begin(), numeric.end());
  const std::size_t sent = expect_each_rejected<datethin_TaskOutcome>(
      generator, "TaskOutcome", cases,
      [&](const Case& c) {
        auto o = outcome(1);
        c.spoil(o);
        outcomes.writer().write(o);
      },
      unsendable);

  // The good outcome ends bunch 1; the same again is a duplicate; one older than bunch 2 is stale.
  outcomes.writer().write(outcome(1));
  ASSERT_TRUE(wait_status(status, "bunch-generator", [](const auto& s) {
    return counter(s, "outcomes.arrived") == 1;
  })) << generator.stderr_text();
  outcomes.writer().write(outcome(1));
  auto old = outcome(2);
  old.header.wall_time_ns = 1;
  outcomes.writer().write(old);
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(generator, status, "bunch-generator", sent,
                                                       "landing_angle_deg",
                                                       {{"outcomes.arrived", 1},
                                                        {"outcomes.duplicate", 1},
                                                        {"outcomes.stale", 1},
                                                        {"bunches.pending", 1}}));
}

TEST(BadInput, Trajectory) {
  LoneArm a;
  ASSERT_TRUE(a.matched(a.trajectories)) << a.arm.stderr_text();
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));

  using Case = BadCase<datethin_Trajectory>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown kind", "unknown task kind 9", [](auto& t) { set_raw(t.kind, 9); }},
      {"unknown flight model", "flight_model 9 is not a FlightModel",
       [](auto& t) { set_raw(t.flight_model, 9); }},
  };
  std::vector<Case> cases{
      {"task id 0", "task_id 0 is reserved", [](auto& t) { t.task_id = 0; }},
      {"zero dt", "dt_s = 0 must be positive", [](auto& t) { t.dt_s = 0; }},
      {"no waypoints", "no waypoints", [](auto& t) { t.waypoints._length = 0; }},
      {"waypoint times not increasing", "waypoint times not increasing at index 3",
       [](auto& t) { t.waypoints._buffer[3].t_s = t.waypoints._buffer[2].t_s; }},
      {"first waypoint before 0", "first waypoint before t = 0",
       [](auto& t) { t.waypoints._buffer[0].t_s = -0.5; }},
      {"a waypoint beyond the reach", "waypoint 5: ",
       [](auto& t) {
         t.waypoints._buffer[5].position_m = {5.0, 0.0, 1.0};
       }},
      {"goal outside the workspace", "goal outside the workspace",
       [](auto& t) {
         t.goal_m = {3.0, 0.0, 1.0};
       }},
      {"tool orientation zero", "waypoints[4].tool_orientation is not a unit quaternion",
       [](auto& t) {
         t.waypoints._buffer[4].tool_orientation = {0.0, 0.0, 0.0, 0.0};
       }},
      {"oversized: motion of 3 hours", "longer than max_trajectory_s",
       [](auto& t) { t.waypoints._buffer[t.waypoints._length - 1].t_s = 1e4; }},
  };
  {
    TrajectorySample base(1, kGoalA);
    auto numeric = non_finite_cases(base.t);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_Trajectory>(
      a.arm, "Trajectory", cases,
      [&](const Case& c) {
        TrajectorySample s(++next_id, kGoalA);
        c.spoil(s.t);
        a.trajectories.write(s.t);
      },
      unsendable);

  // The next good trajectory runs to its end.
  {
    TrajectorySample good(7, kGoalA);
    a.trajectories.write(good.t);
  }
  const auto done = a.outcome_of(7);
  ASSERT_TRUE(done.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*done)->status, datethin_STATUS_DONE) << dds::get_string((*done)->reason);
  EXPECT_LT((*done)->movement_error_m, 0.005);

  // A long task is running; its revision 2, then 2 again and 1: counted, the task goes on.
  TrajectorySample running(8, kGoalB, 10.0);
  running.t.revision = 2;
  a.trajectories.write(running.t);
  ASSERT_TRUE(wait_until(
      [&] { return a.arm.stderr_text().find("\"task accepted\" task_id=8") != std::string::npos; },
      10s));
  std::size_t refusals = rejected_reasons(a.arm, "Trajectory").size();
  a.trajectories.write(running.t);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "Trajectory", refusals, "duplicate revision 2 of task 8"));
  running.t.revision = 1;
  a.trajectories.write(running.t);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "Trajectory", refusals, "stale revision 1 of task 8"));
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", sent + 2, "stale revision",
                                   {{"duplicate_revisions", 1}, {"stale_revisions", 1}}));
}

TEST(BadInput, TaskCancel) {
  LoneArm a;
  dds::Writer<datethin_TaskCancel> cancels(a.participant);
  ASSERT_TRUE(a.matched(a.trajectories)) << a.arm.stderr_text();
  ASSERT_TRUE(a.matched(cancels));
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));
  const auto cancel = [&](std::uint64_t id) {
    datethin_TaskCancel c{};
    c.task_id = id;
    dds::set_string(c.reason, "operator");
    cancels.write(c);
  };

  std::size_t refusals = 0;
  cancel(0);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "TaskCancel", refusals, "task_id 0 is reserved"));

  // A cancel before the task's trajectory: the trajectory ends it as cancelled on arrival.
  cancel(5);
  ASSERT_TRUE(wait_status(a.status, "arm-sim", [](const auto& s) {
    return counter(s, "cancel.before_trajectory") == 1;
  }));
  {
    TrajectorySample early(5, kGoalA);
    a.trajectories.write(early.t);
  }
  auto o = a.outcome_of(5);
  ASSERT_TRUE(o.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*o)->status, datethin_STATUS_CANCELLED);

  // A running task is cancelled; the same cancel again is a counted duplicate.
  TrajectorySample running(7, kGoalA, 10.0);
  a.trajectories.write(running.t);
  ASSERT_TRUE(wait_until(
      [&] { return a.arm.stderr_text().find("\"task accepted\" task_id=7") != std::string::npos; },
      10s));
  cancel(7);
  o = a.outcome_of(7);
  ASSERT_TRUE(o.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*o)->status, datethin_STATUS_CANCELLED);
  EXPECT_NE(std::string(dds::get_string((*o)->reason)).find("operator"), std::string::npos);
  cancel(7);
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", 1, "task_id 0",
                                   {{"cancel.before_trajectory", 1}, {"cancel.duplicate", 1}}));
}

TEST(BadInput, SafetyStop) {
  LoneArm a;
  dds::Writer<datethin_SafetyStop> safety(a.participant);
  dds::Reader<datethin_ArmState> states(a.participant);
  ASSERT_TRUE(a.matched(safety)) << a.arm.stderr_text();
  const auto stop = [&](const char* source, std::uint32_t command, std::int64_t wall_ns) {
    datethin_SafetyStop s{};
    s.header.wall_time_ns = wall_ns;
    dds::set_string(s.source, source);
    set_raw(s.command, command);
    dds::set_string(s.reason, "bad input test");
    safety.write(s);
  };
  // The mode of the first ArmState published after now (older ones are dropped).
  const auto next_mode = [&]() -> std::optional<std::uint32_t> {
    (void)states.take();
    std::optional<std::uint32_t> mode;
    (void)wait_until(
        [&] {
          for (const auto& s : states.take()) {
            if (s.valid() && !mode) mode = dds::enum_raw(s.data->mode);
          }
          return mode.has_value();
        },
        10s);
    return mode;
  };
  const auto mode_becomes = [&](datethin_ArmMode mode) {
    return wait_until([&] { return next_mode() == static_cast<std::uint32_t>(mode); }, 10s);
  };

  // An unknown command: the DDS writer refuses it (Cyclone checks enums when it serializes).
#if !defined(__SANITIZE_ADDRESS__)  // Cyclone leaks its serialisation buffer on a refused write
  EXPECT_THROW(stop("operator", 7, runtime::wall_now_ns()), dds::Error);
#endif
  std::size_t refusals = 0;
  stop("", datethin_SAFETY_HOLD, runtime::wall_now_ns());
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "SafetyStop", refusals, "source is empty"));
  EXPECT_EQ(next_mode(), static_cast<std::uint32_t>(datethin_ARM_IDLE));  // neither held the arm

  const std::int64_t hold_ns = runtime::wall_now_ns();
  stop("operator", datethin_SAFETY_HOLD, hold_ns);
  ASSERT_TRUE(mode_becomes(datethin_ARM_HOLDING)) << a.arm.stderr_text();
  // A resume older than the hold in force (a late retransmission) must not release the arm.
  stop("operator", datethin_SAFETY_RESUME, hold_ns - 10'000'000'000);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "SafetyStop", refusals, "stale RESUME from operator"));
  EXPECT_EQ(next_mode(), static_cast<std::uint32_t>(datethin_ARM_HOLDING));
  stop("operator", datethin_SAFETY_RESUME, runtime::wall_now_ns());
  ASSERT_TRUE(mode_becomes(datethin_ARM_IDLE)) << a.arm.stderr_text();
  ASSERT_NO_FATAL_FAILURE(expect_status_and_clean_stop(
      a.arm, a.status, "arm-sim", 2, "stale RESUME", {{"safety.stale_resume", 1}}));
}

TEST(BadInput, BunchTruth) {
  LoneArm a;
  dds::Writer<datethin_BunchTruth> truths(a.participant);
  ASSERT_TRUE(a.matched(truths)) << a.arm.stderr_text();
  ASSERT_TRUE(a.matched(a.trajectories));
  ASSERT_TRUE(a.outcomes.reader().wait_for_matched(1, 20s));

  // Oversized: more fruitlets than any bunch has (the IDL bounds allow 720 x 256).
  auto many = std::make_shared<std::vector<datethin_Fruitlet>>(
      256, datethin_Fruitlet{{0.85, 0.12, 1.4}, 0.01});
  auto crowded = std::make_shared<std::vector<datethin_Spikelet>>(200);
  for (auto& sp : *crowded) dds::borrow(sp.fruitlets, many->data(), many->size());
  using Case = BadCase<datethin_BunchTruth>;
  // Unknown enum values: the DDS writer refuses them (Cyclone checks enums when it serializes),
  // so no service sees one; the services check them too.
  std::vector<Case> unsendable{
      {"unknown whorl", "whorl 9 is not a Whorl", [](auto& t) { set_raw(t.whorl, 9); }},
      {"unknown epoch", "epoch 9 is not an Epoch", [](auto& t) { set_raw(t.epoch, 9); }},
  };
  std::vector<Case> cases{
      {"bunch id 0", "bunch_id 0 is reserved", [](auto& t) { t.bunch_id = 0; }},
      {"negative remaining length", "remaining_length_cm = -1 is outside",
       [](auto& t) { t.remaining_length_cm = -1; }},
      {"bundling point 100 m away", "bundling_point_m distance from the base",
       [](auto& t) {
         t.bundling_point_m = {100, 0, 1};
       }},
      {"bunch orientation not a unit quaternion", "bunch_pose.orientation is not a unit quaternion",
       [](auto& t) {
         t.bunch_pose.orientation = {2.0, 0.0, 0.0, 0.0};
       }},
      {"unknown cluster", "spikelets[0].cluster 7 is not 0, 1 or 2",
       [](auto& t) { t.spikelets._buffer[0].cluster = 7; }},
      {"negative fruitlet radius", "spikelets[0].fruitlets[1].radius_m = -0.01 is outside",
       [](auto& t) { t.spikelets._buffer[0].fruitlets._buffer[1].radius_m = -0.01; }},
      {"sway of 200 deg", "sway.amplitude_deg = 200 is outside [0, 90]",
       [](auto& t) { t.sway.amplitude_deg = 200; }},
      {"sway without a period", "sway.period_s = 0 must be positive",
       [](auto& t) {
         t.sway.amplitude_deg = 4;
         t.sway.period_s = 0;
       }},
      {"oversized: 51200 fruitlets", "51200 fruitlets, at most 50000",
       [crowded](auto& t) { dds::borrow(t.spikelets, crowded->data(), crowded->size()); }},
  };
  {
    TruthSample base(1);
    auto numeric = non_finite_cases(base.t);
    cases.insert(cases.end(), numeric.begin(), numeric.end());
  }
  std::uint64_t next_id = 1000;
  const std::size_t sent = expect_each_rejected<datethin_BunchTruth>(
      a.arm, "BunchTruth", cases,
      [&](const Case& c) {
        TruthSample s(++next_id);
        c.spoil(s.t);
        truths.write(s.t);
      },
      unsendable);

  // The good truth of bunch 7, then the same again and an older one (with another L): counted.
  TruthSample good(7);
  truths.write(good.t);
  // Taken before the same again is written: keep-last 1 per bunch, so a second write that reached
  // the arm's history first would replace the first one, and nothing would be a duplicate.
  ASSERT_TRUE(wait_status(a.status, "arm-sim", [](const auto& s) {
    return counter(s, "truth.accepted") >= 1;
  })) << a.arm.stderr_text();
  std::size_t refusals = rejected_reasons(a.arm, "BunchTruth").size();
  truths.write(good.t);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "BunchTruth", refusals, "duplicate BunchTruth for bunch 7"));
  good.t.header.source_time_ns -= 1;
  good.t.remaining_length_cm = 30.0;
  truths.write(good.t);
  ASSERT_NO_FATAL_FAILURE(
      expect_one_more_rejection(a.arm, "BunchTruth", refusals, "stale BunchTruth for bunch 7"));

  // Bunch 7's cut is scored against the good truth.
  TrajectorySample cut(7, kGoalA);
  cut.t.bunch_id = 7;
  a.trajectories.write(cut.t);
  const auto o = a.outcome_of(7);
  ASSERT_TRUE(o.has_value()) << a.arm.stderr_text();
  EXPECT_EQ((*o)->status, datethin_STATUS_DONE) << dds::get_string((*o)->reason);
  EXPECT_DOUBLE_EQ((*o)->true_remaining_length_cm, 14.0);
  EXPECT_EQ((*o)->fruits_left, 1);
  EXPECT_EQ((*o)->fruits_target, 1);
  ASSERT_NO_FATAL_FAILURE(
      expect_status_and_clean_stop(a.arm, a.status, "arm-sim", sent + 2, "stale BunchTruth",
                                   {{"truth.duplicate", 1}, {"truth.stale", 1}}));
}
