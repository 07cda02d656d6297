#include "generator_node.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/bunch/ground_truth.hpp"
#include "datethin/bunch/sonar.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/log.hpp"

#include <array>
#include <type_traits>

namespace datethin::generator {
namespace {

// Salts that give each purpose its own stream from a bunch's seed.
constexpr std::uint64_t kSwaySalt = 0x5357415950484153ULL;  // a bunch's sway phase
constexpr std::uint64_t kSonarSalt = 0x50A4ULL;  // a bunch's sonar noise (as docs/bunch-model.md)
constexpr std::uint64_t kClutterSalt =
    0xBAC6A0D5ULL;  // the background, as the dataset writer draws it

constexpr auto kTickPeriod = std::chrono::milliseconds(10);

std::uint32_t total_matched(dds_entity_t writer) {
  dds_publication_matched_status_t st{};
  (void)dds_get_publication_matched_status(writer, &st);
  return st.total_count;
}

std::string ledger_path(const dds::ServiceNode& node, const GeneratorSettings& settings) {
  return settings.ended_file.empty()
             ? default_ended_file(node.participant().domain_id(), node.instance())
             : settings.ended_file;
}

}  // namespace

BunchGeneratorNode::BunchGeneratorNode(dds::ServiceNode& node, GeneratorSettings settings)
    : node_(node),
      settings_(std::move(settings)),
      labels_{settings_.camera_id, settings_.sonar_id, settings_.tree_label, settings_.row_label},
      sway_settings_{settings_.sway ? settings_.sway_amplitude_deg : 0.0, settings_.sway_period_s,
                     settings_.sway_axis_azimuth_deg, settings_.sway_stalk_length_m},
      truth_writer_(node.create_writer<datethin_BunchTruth>()),
      frame_writer_(node.create_writer<datethin_CameraFrame>()),
      sonar_writer_(node.create_writer<datethin_SonarReading>()),
      outcome_writer_(node.create_writer<datethin_TaskOutcome>()),
      ledger_(ledger_path(node, settings_), settings_.resume_since_wall_ns),
      logic_(settings_, batch_mix_engine(settings_.seed), ledger_.ended()) {
  node_.subscribe<datethin_TaskOutcome>(
      [this](const auto& s) { apply(logic_.on_outcome(*s.data)); });
  node_.subscribe<datethin_TaskParameters>(
      [this](const auto& s) { apply(logic_.on_parameters(*s.data)); });
  if (settings_.mount == CameraMount::arm) {
    node_.subscribe<datethin_ArmState>([this](const auto& s) {
      apply(logic_.on_arm_state(*s.data, runtime::monotonic_now_ns()));
    });
  }
  if (settings_.resume_since_wall_ns) {
    node_.log().info("\"ended before restart\" file={} bunches={} malformed_lines={}",
                     runtime::quoted(ledger_.path()), logic_.ended(), ledger_.malformed_lines());
  }
  node_.every(kTickPeriod, [this] { tick(); });
  apply(logic_.counters());
  node_.log().info(
      "\"generator ready\" count={} rate_hz={} combination={} seed={} first_id={} frame={}x{} "
      "clutter={} sway={} "
      "camera_rate_hz={} outcome_timeout_s={} camera={} wait_matched={}",
      settings_.count, settings_.rate_hz,
      settings_.whorl ? "w" + std::to_string(static_cast<int>(*settings_.whorl)) + "e" +
                            std::to_string(static_cast<int>(*settings_.epoch))
                      : std::string("mix"),
      settings_.seed, settings_.first_id, settings_.fixed_camera.width_px,
      settings_.fixed_camera.height_px, settings_.clutter, settings_.sway, settings_.camera_rate_hz,
      settings_.outcome_timeout_s, settings_.mount == CameraMount::arm ? "arm" : "fixed",
      settings_.wait_matched);
}

void BunchGeneratorNode::tick() {
  const double elapsed_s = elapsed_.update(node_.clock().now_ns(), node_.clock().simulated());
  if (logic_.finished()) return;
  apply(logic_.tick(now(elapsed_s), readers()));
  apply(logic_.end_tick());
}

Instant BunchGeneratorNode::now(double elapsed_s) const {
  return {elapsed_s, runtime::monotonic_now_ns(), runtime::wall_now_ns()};
}

Readers BunchGeneratorNode::readers() const {
  Readers readers{{}, readers_ever()};
  // Only the start looks at the readers matched now.
  if (!logic_.started()) {
    readers.matched = {frame_writer_.matched(), sonar_writer_.matched(), truth_writer_.matched()};
  }
  return readers;
}

ReaderCounts BunchGeneratorNode::readers_ever() const {
  return {total_matched(frame_writer_.handle()), total_matched(sonar_writer_.handle()), 0};
}

void BunchGeneratorNode::apply(const GeneratorEvents& events) {
  for (const GeneratorEvent& event : events) apply_one(event);
}

void BunchGeneratorNode::apply_one(const GeneratorEvent& event) {
  std::visit(
      [this](const auto& e) {
        using E = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<E, LogLine>) {
          runtime::write(node_.log(), e);
        } else if constexpr (std::is_same_v<E, ErrorReport>) {
          node_.error(e.message);
        } else if constexpr (std::is_same_v<E, dds::InputRefusal>) {
          node_.reject(e.input, e.refusal);
        } else if constexpr (std::is_same_v<E, CounterAdd>) {
          node_.add_to_counter(e.name);
        } else if constexpr (std::is_same_v<E, CounterSet>) {
          node_.set_counter(e.name, e.value);
        } else if constexpr (std::is_same_v<E, BunchOffer>) {
          publish_bunch(e);
        } else if constexpr (std::is_same_v<E, FrameOffer>) {
          publish_frame(e);
        } else if constexpr (std::is_same_v<E, BunchFailure>) {
          publish_failure(e);
        } else if constexpr (std::is_same_v<E, EndedBunch>) {
          record_ended(e.bunch_id);
        } else if constexpr (std::is_same_v<E, TruthDisposal>) {
          // Dispose tells readers the bunch is done; unregister frees the instances (bounded
          // memory).
          node_.retire(truth_writer_, e.bunch_id, dds::QosLimits::kRetireGrace,
                       dds::ServiceNode::Retire::dispose_and_unregister);
        } else if constexpr (std::is_same_v<E, FramesDone>) {
          renderings_.erase(e.bunch_id);
        } else if constexpr (std::is_same_v<E, StateChange>) {
          node_.set_state(e.state);
        } else {
          static_assert(std::is_same_v<E, Stop>);
          node_.stop();
        }
      },
      event);
}

void BunchGeneratorNode::publish_bunch(const BunchOffer& offer) {
  const std::uint64_t id = offer.bunch_id;
  try {
    bunch::Bunch built =
        bunch::generate_bunch(offer.whorl, offer.epoch, offer.seed, settings_.rules);
    const Eigen::Isometry3d rest_base_T_bunch =
        bunch::default_bunch_pose(built, settings_.fixed_camera, settings_.bunch_distance_m);
    bunch::Engine sway_engine(bunch::mix_seed(offer.seed ^ kSwaySalt));
    const SwayMotion sway =
        make_sway(built, rest_base_T_bunch, sway_settings_, node_.clock().now_ns(), sway_engine);
    Rendering r{std::move(built), rest_base_T_bunch, sway,
                bunch::Engine(bunch::mix_seed(offer.seed ^ kSonarSalt))};
    TruthSample truth(id, r.bunch, r.rest_base_T_bunch, r.sway, settings_.fixed_camera);
    // Truth first (transient-local: arm-sim has it before any task reaches it), then the sensors.
    if (!node_.publish(truth_writer_, truth.sample()))
      throw std::runtime_error("BunchTruth write failed");
    if (offer.base_T_camera) publish_view(id, r, *offer.base_T_camera);
    node_.log().info(
        "\"bunch published\" bunch_id={} seed={} whorl={} epoch={} fruitlet_load={} "
        "remaining_length_cm={:.2f} "
        "target_fruits_left={} spikelets={}",
        id, offer.seed, static_cast<int>(offer.whorl), static_cast<int>(offer.epoch),
        truth.sample().fruitlet_load, truth.sample().remaining_length_cm,
        truth.sample().target_fruits_left, r.bunch.spikelets.size());
    for (const std::string& counter : offer.counters) node_.add_to_counter(counter);
    if (offer.keep_for_frames) renderings_.insert_or_assign(id, std::move(r));
  } catch (const std::exception& e) {
    apply(logic_.on_bunch_not_published(id, e.what()));
  }
}

void BunchGeneratorNode::publish_frame(const FrameOffer& offer) {
  const auto it = renderings_.find(offer.bunch_id);
  if (it != renderings_.end()) publish_view(offer.bunch_id, it->second, offer.base_T_camera);
}

void BunchGeneratorNode::publish_failure(const BunchFailure& failure) {
  datethin_TaskOutcome o = failure.outcome;
  apply(logic_.on_failure_written(o.task_id, node_.publish(outcome_writer_, o)));
}

void BunchGeneratorNode::publish_view(std::uint64_t bunch_id, Rendering& r,
                                      const Eigen::Isometry3d& base_T_camera) {
  // One capture instant for the pose, the image and the sonar; the header is stamped after the
  // render, later by the render time (a few ms at 640x480).
  const std::int64_t capture_ns = node_.clock().now_ns();
  const Eigen::Isometry3d base_T_bunch = r.sway.pose_at(r.rest_base_T_bunch, capture_ns);
  bunch::PinholeCamera camera = settings_.fixed_camera;
  camera.base_T_camera = base_T_camera;
  bunch::RenderOptions options;
  options.clutter = settings_.clutter;
  options.clutter_seed = bunch::mix_seed(r.bunch.seed ^ kClutterSalt);
  renderer_.render(r.bunch, base_T_bunch, camera, options, image_);
  const std::uint64_t sequence = ++frame_sequence_;
  logic_.on_frame_written(bunch_id, readers_ever());

  bunch::SonarConfig sonar;
  sonar.base_T_sonar = base_T_camera;  // beside the camera, same axes (DESIGN 4.2)
  sonar.load_relative_error = settings_.sonar_load_error_fraction;
  sonar.range_error_m = settings_.sonar_range_error_m;
  const bunch::SonarReading measured =
      bunch::read_sonar(r.bunch, base_T_bunch, sonar, r.sonar_noise);

  // Sonar before the frame: a fusion stage that pairs them finds the reading already there.
  datethin_SonarReading reading{};
  fill_sonar_reading(reading, measured, base_T_camera, sonar.load_relative_error, bunch_id,
                     sequence, labels_);
  node_.publish(sonar_writer_, reading);
  datethin_CameraFrame frame{};
  fill_camera_frame(frame, image_, camera, bunch_id, sequence, r.bunch, labels_);
  if (node_.publish(frame_writer_, frame)) node_.add_to_counter("frames.published");
}

void BunchGeneratorNode::record_ended(std::uint64_t bunch_id) {
  try {
    ledger_.record(bunch_id, runtime::wall_now_ns());
  } catch (const std::exception& e) {
    // The batch goes on; only a restart would publish this bunch again.
    node_.error(e.what());
  }
}

void BunchGeneratorNode::log_pending_on_stop() const {
  if (const auto line = logic_.pending_on_stop()) runtime::write(node_.log(), *line);
}

}  // namespace datethin::generator
