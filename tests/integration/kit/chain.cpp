#include "chain.hpp"
#include "design.hpp"
#include "recorded.hpp"

#include "arm_parts.hpp"
#include "generator_config.hpp"
#include "samples.hpp"

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"
#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/dds/fields.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/recording/recording.hpp"
#include "datethin/robot/cut_score.hpp"
#include "datethin/vision/perception.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include <unistd.h>

namespace datethin::testkit {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// A smooth made-up L [cm] over a fixed pseudo-random design of task parameters (a small LCG: the
// test needs no library RNG). Kernel regression predicts weighted means of the training L, so
// every goal stays 25-35 cm from the bundling point, inside the arm's reach; the test checks that
// the chain computes what the libraries compute, not how good the model is.
void write_training_csv(const fs::path& csv, std::uint64_t seed) {
  std::ofstream f(csv);
  f << "FL,LS,WS,AS,L\n";
  DesignDraws draws(seed);
  const auto uniform = [&draws](double lo, double hi) { return draws.uniform(lo, hi); };
  // The ranges sensor-fusion reports for the generator's bunches at 640x480 (all nine
  // combinations).
  for (int i = 0; i < 300; ++i) {
    const double fl = uniform(100, 7500), ls = uniform(40, 120), ws = uniform(20, 95),
                 as = uniform(-90, 90);
    f << fl << "," << ls << "," << ws << "," << as << "," << 25.0 + 10.0 * (ls - 40.0) / 80.0
      << "\n";
  }
}

// One kernel-regression model per whorl x epoch (a fraction of a second each).
fs::path train_models(const fs::path& dir) {
  const auto models = dir / "models";
  fs::create_directories(models);
  write_training_csv(dir / "train.csv", 11);
  for (int w = 1; w <= 3; ++w) {
    for (int e = 1; e <= 3; ++e) {
      const auto out =
          models / ("thinning_w" + std::to_string(w) + "_e" + std::to_string(e) + ".json");
      std::string err;
      const auto r =
          run_to_end(bin_path("datethin-learn"),
                     {"train", "--data", (dir / "train.csv").string(), "--inputs", "FL,LS,WS,AS",
                      "--outputs", "L", "--out", out.string(), "--method", "kernel", "--whorl",
                      std::to_string(w), "--epoch", std::to_string(e), "--seed", "3"},
                     std::nullopt, 60s, nullptr, &err);
      EXPECT_TRUE(r.exited && r.code == 0) << err;
    }
  }
  return models;
}

template <class T>
T copy_plain(const void* sample) {  // for types without sequences
  T out;
  std::memcpy(static_cast<void*>(&out), sample, sizeof(T));
  return out;
}

struct Frame {
  std::vector<std::uint8_t> pixels;
  std::uint64_t frame_sequence = 0;
  vision::CameraIntrinsics intrinsics;
  Eigen::Isometry3d base_T_camera = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond orientation{1, 0, 0, 0};  // as published (TaskParameters carries the same)
};

struct Recorded {
  std::map<std::uint64_t, std::vector<datethin_TaskOutcome>> outcomes;
  std::map<std::uint64_t, armsim::TruthSummary> truth;
  std::map<std::uint64_t, std::pair<int, int>> combination;  // whorl, epoch
  std::map<std::uint64_t, std::uint32_t> fruitlet_load;
  std::map<std::uint64_t, Frame> first_frame;
  std::map<std::pair<std::uint64_t, std::uint64_t>, datethin_SonarReading>
      sonar;                                                    // (bunch, frame sequence)
  std::map<std::uint64_t, datethin_TaskParameters> parameters;  // newest revision
};

Recorded read_recording(const fs::path& db) {
  Recorded r;
  for_each_recorded(db, [&](const std::string& topic, const void* p) {
    if (topic == "TaskOutcome") {
      const auto o = copy_plain<datethin_TaskOutcome>(p);
      r.outcomes[o.task_id].push_back(o);
    } else if (topic == "BunchTruth") {
      const auto& t = *static_cast<const datethin_BunchTruth*>(p);
      r.truth[t.bunch_id] = armsim::summarize(t);
      r.combination[t.bunch_id] = {static_cast<int>(dds::enum_raw(t.whorl)),
                                   static_cast<int>(dds::enum_raw(t.epoch))};
      r.fruitlet_load[t.bunch_id] = t.fruitlet_load;
    } else if (topic == "CameraFrame") {
      const auto& f = *static_cast<const datethin_CameraFrame*>(p);
      if (r.first_frame.contains(f.bunch_id)) return;
      Frame frame;
      const auto px = dds::view(f.pixels);
      frame.pixels.assign(px.begin(), px.end());
      frame.frame_sequence = f.frame_sequence;
      const auto& k = f.intrinsics;
      frame.intrinsics = {k.fx_px, k.fy_px, k.cx_px, k.cy_px, {}};
      const auto& q = f.camera_pose.orientation;
      frame.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
      frame.base_T_camera.linear() =
          Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
      const auto& t = f.camera_pose.position_m;
      frame.base_T_camera.translation() = Eigen::Vector3d(t.x, t.y, t.z);
      r.first_frame[f.bunch_id] = std::move(frame);
    } else if (topic == "SonarReading") {
      const auto reading = copy_plain<datethin_SonarReading>(p);
      r.sonar[{reading.bunch_id, reading.frame_sequence}] = reading;
    } else if (topic == "TaskParameters") {
      const auto tp = copy_plain<datethin_TaskParameters>(p);
      auto [it, inserted] = r.parameters.emplace(tp.task_id, tp);
      if (!inserted && tp.revision > it->second.revision) it->second = tp;
    }
  });
  return r;
}

Eigen::Vector3d vec(const datethin_Vector3& v) {
  return {v.x, v.y, v.z};
}

}  // namespace

ChainRun prepare_chain(const std::string& name, std::uint32_t domain) {
  ChainRun run;
  run.domain = domain;
  run.work.reset(new datethin::test_support::TempDir(name), [](datethin::test_support::TempDir* t) {
    t->keep_if_failed();
    delete t;
  });
  run.dir = run.work->path();
  run.models = train_models(run.dir);
  run.db = run.dir / "run.db";
  // The main job's camera place (scripts/run.sh): the bunch hangs inside the arm's reach.
  run.generator_json = run.dir / "generator.json";
  std::ofstream(run.generator_json) << R"({"camera_x_m": -0.5})";
  // The planner runs with its defaults: the default keep-out, and the thinning motion that comes
  // to the cut point from the side and retreats after the cut (docs/tdmp-planner.md).
  return run;
}

void run_chain(const ChainRun& run, const Placement& placement) {
  const auto where = [&](const std::string& service) {
    return placement ? placement(service) : LaunchOptions{};
  };
  Process recorder(bin_path("recorder"), {"record", "--out", run.db.string()}, run.domain,
                   where("recorder"));
  Process fusion(bin_path("sensor-fusion"), {}, run.domain, where("sensor-fusion"));
  Process mapper(bin_path("meta-mapper"), {"--models", run.models.string()}, run.domain,
                 where("meta-mapper"));
  Process planner(bin_path("tdmp-planner"), {}, run.domain, where("tdmp-planner"));
  // A queue deep enough for the whole batch: under a sanitizer the arm falls behind the bunch rate,
  // and this check is about the chain's results, not the arm's backlog ("arm busy", tested by
  // Load).
  Process arm(bin_path("arm-sim"),
              {"--instance", "arm-1", "--rate-factor", "20", "--set", "max_queued_tasks=64"},
              run.domain, where("arm-sim"));
  // CameraFrame and SonarReading are volatile: start when sensor-fusion and the recorder listen.
  Process generator(
      bin_path("bunch-generator"),
      {"--count", std::to_string(run.bunches), "--mix", "--seed", std::to_string(run.seed),
       "--rate", "0.5", "--width", std::to_string(run.width_px), "--height",
       std::to_string(run.height_px), "--wait-matched", "2", "--outcome-timeout", "600", "--config",
       run.generator_json.string()},
      run.domain, where("bunch-generator"));
  const auto generated = generator.wait_for_exit(100s);
  ASSERT_TRUE(generated.has_value()) << "bunch-generator did not finish\n"
                                     << generator.stderr_text();
  EXPECT_TRUE(generated->exited && generated->code == 0) << generator.stderr_text();
  for (auto* p : {&arm, &planner, &mapper, &fusion, &recorder}) {
    const auto stopped = p->stop();
    EXPECT_TRUE(stopped.exited && stopped.code == 0) << p->stderr_text();
  }
}

void check_chain(const ChainRun& run) {
  const auto bunches = static_cast<std::uint64_t>(run.bunches);
  const fs::path& dir = run.dir;
  const fs::path& models = run.models;
  const Recorded rec = read_recording(run.db);
  ASSERT_EQ(rec.truth.size(), static_cast<std::size_t>(bunches));

  // The offline path's pieces: the generator's camera, the same models, the mapper's settings.
  const auto generator_config = generator::config_schema().load(run.generator_json.string());
  const bunch::PinholeCamera camera =
      generator::camera_from_config(generator_config, run.width_px, run.height_px);
  bunch::BunchRenderer renderer;

  int done = 0;
  std::map<std::pair<int, int>, std::vector<std::pair<std::uint64_t, std::array<double, 4>>>>
      mapping_rows;
  for (std::uint64_t id = 1; id <= bunches; ++id) {
    SCOPED_TRACE("bunch " + std::to_string(id));
    // Exactly one outcome per bunch id; anything but DONE names its stage and reason.
    const auto it = rec.outcomes.find(id);
    ASSERT_NE(it, rec.outcomes.end()) << "no TaskOutcome";
    ASSERT_EQ(it->second.size(), 1U) << "more than one TaskOutcome";
    const datethin_TaskOutcome& o = it->second.front();
    if (o.status != datethin_STATUS_DONE) {
      std::printf("chain: bunch %llu %s at %s: %s\n", static_cast<unsigned long long>(id),
                  std::string(dds::enum_name(o.status)).c_str(),
                  std::string(dds::enum_name(o.stage)).c_str(),
                  std::string(dds::get_string(o.reason)).c_str());
      EXPECT_NE(o.stage, datethin_STAGE_UNKNOWN);
      EXPECT_FALSE(dds::get_string(o.reason).empty()) << dds::enum_name(o.status);
      // With the side approach the default keep-out refuses none of these bunches; what is not
      // done is out of the arm's reach (the workspace shell, or no IK solution at the arm).
      const std::string reason(dds::get_string(o.reason));
      EXPECT_THAT(reason, testing::AnyOf(testing::HasSubstr("goal outside the workspace"),
                                         testing::HasSubstr("goal unreachable")));
      continue;
    }
    ++done;

    // Same seed, same bunch: regenerated from (seed, index) it has the recorded truth ...
    const auto [whorl, epoch] = rec.combination.at(id);
    const bunch::Bunch built =
        bunch::generate_bunch(static_cast<bunch::Whorl>(whorl), static_cast<bunch::Epoch>(epoch),
                              bunch::bunch_seed(run.seed, id - 1));
    const Eigen::Isometry3d pose = bunch::default_bunch_pose(built, camera);
    EXPECT_EQ(rec.fruitlet_load.at(id), static_cast<std::uint32_t>(bunch::fruitlet_load(built)));
    const bunch::AxialTruth axial = bunch::axial_truth(built, pose, camera);
    EXPECT_EQ(rec.truth.at(id).true_remaining_length_cm, axial.remaining_length_cm);
    EXPECT_EQ(rec.truth.at(id).target_fruits_left, axial.target_fruits_left);
    // ... and the same picture.
    const cv::Mat image = renderer.render(built, pose, camera);
    const Frame& frame = rec.first_frame.at(id);
    ASSERT_EQ(frame.pixels.size(), image.total() * image.elemSize());
    EXPECT_EQ(std::memcmp(frame.pixels.data(), image.data, frame.pixels.size()), 0)
        << "rendered frame differs";

    // Perception on the offline frame with the recorded sonar reading: the TaskParameters.
    const datethin_SonarReading& sonar = rec.sonar.at({id, frame.frame_sequence});
    vision::PerceptionInput in;
    in.bgr = image;
    in.intrinsics = frame.intrinsics;
    in.base_T_camera = frame.base_T_camera;
    in.range = vision::RangeMeasurement{
        .range_m = sonar.range_m, .sensor_position_base_m = vec(sonar.sensor_pose.position_m)};
    in.whorl = whorl;
    in.epoch = epoch;
    const vision::PerceptionResult seen = vision::perceive(in);
    ASSERT_TRUE(seen.found);
    const datethin_TaskParameters& tp = rec.parameters.at(id);
    EXPECT_EQ(tp.revision, 1U);
    EXPECT_DOUBLE_EQ(tp.spikelet_length_cm, seen.spikelet_length_cm);
    EXPECT_DOUBLE_EQ(tp.spikelet_width_cm, seen.spikelet_width_cm);
    EXPECT_DOUBLE_EQ(tp.spikelet_angle_deg, seen.spikelet_angle_deg);
    EXPECT_LT((vec(tp.bundling_point_m) - seen.bundling_point_base_m).norm(), 1e-12);

    // The goal sensor-fusion's estimate implies (docs/meta-mapper.md): bundling point + L along
    // AS in the camera's frontal plane, d_cam = (-sin AS, cos AS, 0).
    const double as_rad = seen.spikelet_angle_deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d direction =
        frame.orientation.normalized() * Eigen::Vector3d(-std::sin(as_rad), std::cos(as_rad), 0.0);
    EXPECT_LT((vec(o.goal_m) -
               (seen.bundling_point_base_m + o.planned_remaining_length_cm * 0.01 * direction))
                  .norm(),
              1e-9);
    mapping_rows[{whorl, epoch}].push_back({id,
                                            {sonar.fruitlet_load_estimate, seen.spikelet_length_cm,
                                             seen.spikelet_width_cm, seen.spikelet_angle_deg}});

    // The arm's scoring as a library call on the cut the arm made.
    const armsim::TruthSummary& truth = rec.truth.at(id);
    const robot::CutScore score = robot::score_cut(vec(o.cut_position_m), vec(o.goal_m),
                                                   armsim::cut_geometry(truth, vec(o.goal_m)));
    // arm-sim's movement error is the tool at the cut against the cut waypoint, which the planner's
    // dwell puts on the goal; the arm then retreats, and DONE means it reached the retreat point.
    EXPECT_LE(o.movement_error_m, 0.002);
    EXPECT_LT(score.movement_error_m, 0.002 + 0.001);
    EXPECT_NEAR(o.achieved_remaining_length_cm, score.achieved_length_m * 100.0, 1e-6);
    EXPECT_EQ(o.fruits_left, score.fruitlets_left);
    EXPECT_EQ(o.fruits_target, truth.target_fruits_left);
    EXPECT_DOUBLE_EQ(o.true_remaining_length_cm, axial.remaining_length_cm);
  }

  // The learned mapping through the offline command on the offline task parameters: the L each
  // outcome was planned for (predict prints floats with 9 significant digits; the model is float).
  for (const auto& [key, rows] : mapping_rows) {
    const auto [whorl, epoch] = key;
    const std::string name = "w" + std::to_string(whorl) + "e" + std::to_string(epoch);
    {
      std::ofstream csv(dir / (name + ".csv"));
      csv.precision(17);
      csv << "FL,LS,WS,AS\n";
      for (const auto& [id, x] : rows)
        csv << x[0] << "," << x[1] << "," << x[2] << "," << x[3] << "\n";
    }
    std::string err;
    const auto r = run_to_end(
        bin_path("datethin-learn"),
        {"predict", "--model",
         (models / ("thinning_w" + std::to_string(whorl) + "_e" + std::to_string(epoch) + ".json"))
             .string(),
         "--data", (dir / (name + ".csv")).string(), "--out",
         (dir / (name + ".pred.csv")).string()},
        std::nullopt, 60s, nullptr, &err);
    ASSERT_TRUE(r.exited && r.code == 0) << err;
    std::ifstream pred(dir / (name + ".pred.csv"));
    std::string line;
    std::getline(pred, line);
    ASSERT_EQ(line, "FL,LS,WS,AS,L,in_domain");
    for (const auto& [id, x] : rows) {
      ASSERT_TRUE(std::getline(pred, line)) << name;
      std::vector<double> cells;
      std::stringstream cols(line);
      for (std::string c; std::getline(cols, c, ',');) cells.push_back(std::stod(c));
      ASSERT_EQ(cells.size(), 6U);
      const datethin_TaskOutcome& o = rec.outcomes.at(id).front();
      EXPECT_NEAR(o.planned_remaining_length_cm, cells[4], 1e-4 * std::abs(cells[4]))
          << "bunch " << id;
    }
  }
  // The agreement above is only worth something when tasks complete: with a model for every
  // combination, the default keep-out and the side approach, only goals beyond the reach are
  // refused (10 of 12 done when this was written: two goals 1.46 and 1.55 m from the shoulder).
  std::printf("chain: %d of %d bunches DONE\n", done, run.bunches);
  EXPECT_GE(done, 3 * run.bunches / 4);
}

}  // namespace datethin::testkit
