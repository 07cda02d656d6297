// The bunch-generator's batch policy without DDS (GeneratorLogic): the start, the --rate schedule
// and its hold for an arm camera, the resumed batch, re-offers and failed bunches, the TaskOutcome
// verdicts, outcome timeouts, the end of the batch with its exit code, and the --mix draw order.
#include "generator_logic.hpp"

#include "datethin/bunch/dataset.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/options.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace datethin::generator;
using datethin::dds::get_string;
using testing::AllOf;
using testing::Contains;
using testing::ElementsAre;
using testing::HasSubstr;
using testing::IsEmpty;

namespace db = datethin::bunch;

constexpr std::int64_t kOneSecondNs = 1'000'000'000;
constexpr std::int64_t kMonotonicStartNs = 50 * kOneSecondNs;
constexpr std::int64_t kWallStartNs = 1'700'000'000 * kOneSecondNs;
// The readers of a running stack: one sensor-fusion (frame, sonar) and one arm (truth).
constexpr Readers kReaders{{1, 1, 1}, {1, 1, 1}};

template <typename T>
std::vector<T> events_of(const GeneratorEvents& events) {
  std::vector<T> out;
  for (const GeneratorEvent& e : events) {
    if (const T* t = std::get_if<T>(&e)) out.push_back(*t);
  }
  return out;
}

// One member of every event of type T, in order.
template <typename T, typename M>
std::vector<M> member_of(const GeneratorEvents& events, M T::*member) {
  std::vector<M> out;
  for (const T& t : events_of<T>(events)) out.push_back(t.*member);
  return out;
}

std::vector<std::uint64_t> offered(const GeneratorEvents& events) {
  return member_of(events, &BunchOffer::bunch_id);
}

std::vector<std::uint64_t> frames(const GeneratorEvents& events) {
  return member_of(events, &FrameOffer::bunch_id);
}

std::vector<std::string> log_text(const GeneratorEvents& events) {
  std::vector<std::string> out = member_of(events, &LogLine::text);
  const std::vector<std::string> errors = member_of(events, &ErrorReport::message);
  out.insert(out.end(), errors.begin(), errors.end());
  return out;
}

std::vector<std::string> counters_added(const GeneratorEvents& events) {
  return member_of(events, &CounterAdd::name);
}

datethin_TaskOutcome outcome_of(std::uint64_t id,
                                std::int64_t wall_ns = kWallStartNs + kOneSecondNs) {
  datethin_TaskOutcome o{};
  o.header.wall_time_ns = wall_ns;
  o.task_id = id;
  o.bunch_id = id;
  o.kind = datethin_TASK_THINNING;
  o.status = datethin_STATUS_DONE;
  o.stage = datethin_STAGE_ARM;
  return o;
}

datethin_TaskParameters parameters_of(std::uint64_t id, std::int64_t wall_ns) {
  datethin_TaskParameters p{};
  p.header.wall_time_ns = wall_ns;
  p.task_id = id;
  return p;
}

datethin_ArmState arm_state() {
  datethin_ArmState s{};
  s.tool_pose.orientation.w = 1.0;
  s.tool_pose.position_m = {0.5, 0.0, 1.0};
  return s;
}

class GeneratorLogicTest : public testing::Test {
 protected:
  GeneratorLogicTest() {
    settings_.count = 3;
    settings_.rate_hz = 2.0;
    settings_.whorl = db::Whorl::first;
    settings_.epoch = db::Epoch::first;
    settings_.outcome_timeout_s = 60.0;
    settings_.reoffer_after_s = 10.0;
    settings_.reoffer_max = 3;
  }

  GeneratorLogic& logic() {
    if (!logic_) logic_.emplace(settings_, batch_mix_engine(settings_.seed), ended_);
    return *logic_;
  }

  static Instant at(double t_s) {
    const auto ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    return {t_s, kMonotonicStartNs + ns, kWallStartNs + ns};
  }

  // One tick at `t_s` as the node runs it: what tick() asks for, the node's reports (every frame
  // written with `readers`' counts, every FAILED outcome written), then end_tick().
  GeneratorEvents tick(double t_s, const Readers& readers = kReaders) {
    GeneratorEvents events = logic().tick(at(t_s), readers);
    GeneratorEvents reports;
    for (const GeneratorEvent& e : events) {
      if (const auto* b = std::get_if<BunchOffer>(&e); b && b->base_T_camera) {
        logic().on_frame_written(b->bunch_id, readers.ever);
      } else if (const auto* f = std::get_if<FrameOffer>(&e)) {
        logic().on_frame_written(f->bunch_id, readers.ever);
      } else if (const auto* x = std::get_if<BunchFailure>(&e)) {
        const GeneratorEvents r = logic().on_failure_written(x->outcome.task_id, true);
        reports.insert(reports.end(), r.begin(), r.end());
      }
    }
    events.insert(events.end(), reports.begin(), reports.end());
    const GeneratorEvents end = logic().end_tick();
    events.insert(events.end(), end.begin(), end.end());
    return events;
  }

  GeneratorSettings settings_;
  std::set<std::uint64_t> ended_;
  std::optional<GeneratorLogic> logic_;
};

TEST_F(GeneratorLogicTest, StartWaitsForEveryReader) {
  settings_.wait_matched = 1;
  const GeneratorEvents waiting = tick(0.0, {{1, 1, 0}, {1, 1, 0}});
  EXPECT_THAT(offered(waiting), IsEmpty());
  EXPECT_THAT(log_text(waiting), Contains(HasSubstr("\"waiting for readers\" CameraFrame=1 "
                                                    "SonarReading=1 BunchTruth=0 wanted=1")));
  EXPECT_FALSE(logic().started());
  const GeneratorEvents started = tick(0.5);
  EXPECT_THAT(log_text(started), Contains(HasSubstr("\"publishing\" readers_CameraFrame=1")));
  EXPECT_THAT(offered(started), ElementsAre(1u));
}

TEST_F(GeneratorLogicTest, RateScheduleOffersOneBunchPerPeriod) {
  EXPECT_THAT(offered(tick(0.0)), ElementsAre(1u));
  EXPECT_THAT(offered(tick(0.49)), IsEmpty());
  EXPECT_THAT(offered(tick(0.5)), ElementsAre(2u));
  EXPECT_THAT(offered(tick(0.9)), IsEmpty());
  EXPECT_THAT(offered(tick(1.0)), ElementsAre(3u));
  EXPECT_THAT(offered(tick(5.0)), IsEmpty());
}

TEST_F(GeneratorLogicTest, ScheduleBehindCatchesUpAFewFramesPerTick) {
  settings_.count = 10;
  EXPECT_THAT(offered(tick(0.0)), ElementsAre(1u));
  // At 2 Hz, 4 s later eight more are due: they come kMaxFramesPerTick a tick, in order.
  std::vector<std::uint64_t> caught_up;
  for (int i = 0; i < 4; ++i) {
    const std::vector<std::uint64_t> ids = offered(tick(4.0 + 0.01 * i));
    EXPECT_EQ(ids.size(), kMaxFramesPerTick);
    caught_up.insert(caught_up.end(), ids.begin(), ids.end());
  }
  EXPECT_THAT(caught_up, ElementsAre(2u, 3u, 4u, 5u, 6u, 7u, 8u, 9u));
  EXPECT_THAT(offered(tick(4.1)), IsEmpty());
  EXPECT_THAT(offered(tick(4.5)), ElementsAre(10u));
}

TEST_F(GeneratorLogicTest, FullOfferCarriesTheSeedAndCombinationAndKeepsTheBunchForReoffers) {
  const std::vector<BunchOffer> offers = events_of<BunchOffer>(tick(0.0));
  ASSERT_EQ(offers.size(), 1u);
  EXPECT_EQ(offers[0].index, 0u);
  EXPECT_EQ(offers[0].seed, db::bunch_seed(settings_.seed, 0));
  EXPECT_EQ(offers[0].whorl, db::Whorl::first);
  ASSERT_TRUE(offers[0].base_T_camera.has_value());
  EXPECT_TRUE(offers[0].base_T_camera->isApprox(settings_.fixed_camera.base_T_camera));
  EXPECT_TRUE(offers[0].keep_for_frames);
  EXPECT_THAT(offers[0].counters, ElementsAre("bunches.published"));
}

TEST_F(GeneratorLogicTest, ArmCameraWithoutFreshArmStateHoldsTheSchedule) {
  settings_.mount = CameraMount::arm;
  settings_.arm_state_max_age_s = 1.0;
  const GeneratorEvents held = tick(0.0);
  EXPECT_THAT(offered(held), IsEmpty());
  EXPECT_THAT(log_text(held), Contains(HasSubstr("\"waiting for ArmState\" arm_id=(any)")));
  EXPECT_THAT(offered(tick(0.7)), IsEmpty());
  EXPECT_THAT(logic().on_arm_state(arm_state(), at(0.75).monotonic_ns), IsEmpty());
  EXPECT_THAT(offered(tick(0.8)), ElementsAre(1u));
  EXPECT_THAT(offered(tick(1.1)), IsEmpty());  // the rate resumed from the last hold, at 0.7 s
  EXPECT_THAT(offered(tick(1.2)), ElementsAre(2u));
  EXPECT_THAT(offered(tick(1.8)), IsEmpty());  // the ArmState is 1.05 s old
}

TEST_F(GeneratorLogicTest, ArmStateOfAnotherArmIsIgnoredAndABadOneRefused) {
  settings_.mount = CameraMount::arm;
  settings_.arm_id = "arm-1";
  datethin_ArmState other = arm_state();
  datethin::dds::set_string(other.arm_id, "arm-2");
  EXPECT_THAT(logic().on_arm_state(other, at(0.0).monotonic_ns), IsEmpty());
  datethin_ArmState bad = arm_state();
  datethin::dds::set_string(bad.arm_id, "arm-1");
  bad.tool_pose.orientation.w = 2.0;
  const std::vector<datethin::dds::InputRefusal> refused =
      events_of<datethin::dds::InputRefusal>(logic().on_arm_state(bad, at(0.0).monotonic_ns));
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0].input, "ArmState");
  EXPECT_THAT(refused[0].refusal.reason(), HasSubstr("orientation"));
  EXPECT_THAT(offered(tick(0.1)), IsEmpty());
}

TEST_F(GeneratorLogicTest, ResumedBatchSkipsEndedBunchesAndOffersInFlightOnesTruthOnly) {
  settings_.resume_since_wall_ns = kWallStartNs - 100 * kOneSecondNs;
  ended_ = {1, 99};  // 99 is not of this batch
  EXPECT_THAT(logic().on_parameters(parameters_of(2, kWallStartNs - kOneSecondNs)), IsEmpty());
  const GeneratorEvents settling = tick(0.0);
  EXPECT_THAT(offered(settling), IsEmpty());
  EXPECT_THAT(log_text(settling), Contains(HasSubstr("\"resuming batch\"")));
  const GeneratorEvents resumed = tick(1.5);
  EXPECT_THAT(log_text(resumed), Contains(HasSubstr("ended_before_restart=1 "
                                                    "in_flight_before_restart=1")));
  EXPECT_THAT(counters_added(resumed), Contains("bunches.ended_before_restart"));
  const std::vector<BunchOffer> offers = events_of<BunchOffer>(resumed);
  ASSERT_EQ(offers.size(), 2u);
  EXPECT_EQ(offers[0].bunch_id, 2u);
  EXPECT_FALSE(offers[0].base_T_camera.has_value());
  EXPECT_THAT(offers[0].counters,
              ElementsAre("bunches.in_flight_before_restart", "bunches.published"));
  EXPECT_EQ(offers[1].bunch_id, 3u);  // in full, in the schedule's first slot
  EXPECT_TRUE(offers[1].base_T_camera.has_value());
}

TEST_F(GeneratorLogicTest, OutcomeBeforeTheRestartEndsItsBunchBeforeTheStart) {
  settings_.resume_since_wall_ns = kWallStartNs - 100 * kOneSecondNs;
  const GeneratorEvents events = logic().on_outcome(outcome_of(3, kWallStartNs - kOneSecondNs));
  EXPECT_THAT(events_of<EndedBunch>(events), testing::SizeIs(1));
  EXPECT_THAT(log_text(events), Contains(HasSubstr("\"outcome before restart\" bunch_id=3")));
  (void)tick(0.0);
  EXPECT_THAT(offered(tick(1.5)), ElementsAre(1u));
  EXPECT_THAT(offered(tick(2.0)), ElementsAre(2u));
  EXPECT_THAT(offered(tick(2.5)), IsEmpty());
}

TEST_F(GeneratorLogicTest, SwayingBunchGetsAFrameEveryCameraPeriodAndSkipsWhenBehind) {
  settings_.count = 1;
  settings_.sway = true;
  settings_.camera_rate_hz = 10.0;
  EXPECT_TRUE(events_of<BunchOffer>(tick(0.0)).at(0).keep_for_frames);
  EXPECT_THAT(frames(tick(0.05)), IsEmpty());
  EXPECT_THAT(frames(tick(0.1)), ElementsAre(1u));
  EXPECT_THAT(frames(tick(0.35)), ElementsAre(1u));  // one frame, not the two it missed
  EXPECT_THAT(frames(tick(0.4)), IsEmpty());
  EXPECT_THAT(frames(tick(0.46)), ElementsAre(1u));
}

TEST_F(GeneratorLogicTest, BunchIsOfferedAgainFirstOnlyWhenAFrameAndASonarReaderJoined) {
  settings_.count = 1;
  (void)tick(0.0);
  EXPECT_THAT(frames(tick(10.0)), IsEmpty());                   // nobody joined
  EXPECT_THAT(frames(tick(10.1, {{}, {2, 1, 1}})), IsEmpty());  // a frame reader only
  const GeneratorEvents again = tick(10.2, {{}, {2, 2, 1}});
  EXPECT_THAT(frames(again), ElementsAre(1u));
  EXPECT_THAT(counters_added(again), Contains("bunches.reoffered"));
  EXPECT_THAT(log_text(again), Contains(AllOf(HasSubstr("\"bunch offered again\" bunch_id=1 "
                                                        "offer=2"),
                                              HasSubstr("joined since"))));
  // Once offered again, the quiet period alone decides.
  EXPECT_THAT(frames(tick(20.3, {{}, {2, 2, 1}})), ElementsAre(1u));
}

TEST_F(GeneratorLogicTest, BunchWithTaskParametersIsNotOfferedAgain) {
  settings_.count = 1;
  (void)tick(0.0);
  const GeneratorEvents seen = logic().on_parameters(parameters_of(1, kWallStartNs));
  EXPECT_THAT(events_of<FramesDone>(seen), testing::SizeIs(1));
  EXPECT_THAT(frames(tick(10.0, {{}, {2, 2, 1}})), IsEmpty());
}

TEST_F(GeneratorLogicTest, BunchFailsAfterReofferMaxPlusOneOffers) {
  settings_.count = 1;
  const Readers joined{{}, {2, 2, 1}};
  (void)tick(0.0);
  EXPECT_THAT(frames(tick(10.0, joined)), ElementsAre(1u));
  EXPECT_THAT(frames(tick(20.0, joined)), ElementsAre(1u));
  EXPECT_THAT(frames(tick(30.0, joined)), ElementsAre(1u));
  const GeneratorEvents failed = tick(40.0, joined);
  EXPECT_THAT(frames(failed), IsEmpty());
  const std::vector<BunchFailure> failures = events_of<BunchFailure>(failed);
  ASSERT_EQ(failures.size(), 1u);
  const datethin_TaskOutcome& o = failures[0].outcome;
  EXPECT_EQ(o.task_id, 1u);
  EXPECT_EQ(o.status, datethin_STATUS_FAILED);
  EXPECT_EQ(o.stage, datethin_STAGE_GENERATOR);
  EXPECT_THAT(std::string(get_string(o.reason)), HasSubstr("no TaskParameters after 4 offers"));
  EXPECT_THAT(log_text(failed), Contains(HasSubstr("bunch 1 failed: no TaskParameters")));
  EXPECT_THAT(events_of<TruthDisposal>(failed), testing::SizeIs(1));
  EXPECT_THAT(events_of<EndedBunch>(failed), testing::SizeIs(1));  // its outcome was written
}

TEST_F(GeneratorLogicTest, InvalidOutcomeIsRefused) {
  (void)tick(0.0);
  datethin_TaskOutcome o = outcome_of(1);
  o.bunch_id = 2;
  const std::vector<datethin::dds::InputRefusal> refused =
      events_of<datethin::dds::InputRefusal>(logic().on_outcome(o));
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0].input, "TaskOutcome");
  EXPECT_THAT(refused[0].refusal.reason(), HasSubstr("differs from task_id 1"));
  EXPECT_EQ(logic().pending(), 1u);
}

TEST_F(GeneratorLogicTest, OutcomeOfAnotherKindIsCountedAndEndsNothing) {
  (void)tick(0.0);
  datethin_TaskOutcome o = outcome_of(1);
  o.kind = datethin_TASK_THROWING;
  EXPECT_THAT(counters_added(logic().on_outcome(o)), ElementsAre("outcomes.other_tasks"));
  EXPECT_EQ(logic().pending(), 1u);
}

TEST_F(GeneratorLogicTest, OutcomeOfABunchNotPublishedIsCountedAsAnotherTask) {
  (void)tick(0.0);
  EXPECT_THAT(counters_added(logic().on_outcome(outcome_of(2))),
              ElementsAre("outcomes.other_tasks"));
}

TEST_F(GeneratorLogicTest, DuplicateOutcomeIsCounted) {
  (void)tick(0.0);
  (void)logic().on_outcome(outcome_of(1));
  EXPECT_THAT(counters_added(logic().on_outcome(outcome_of(1))), ElementsAre("outcomes.duplicate"));
}

TEST_F(GeneratorLogicTest, OutcomeOlderThanTheBunchIsCountedAsStale) {
  (void)tick(0.0);
  const GeneratorEvents events = logic().on_outcome(outcome_of(1, kWallStartNs - kOneSecondNs));
  EXPECT_THAT(counters_added(events), ElementsAre("outcomes.stale"));
  EXPECT_THAT(log_text(events), Contains(HasSubstr("older than the bunch")));
  EXPECT_EQ(logic().pending(), 1u);
}

TEST_F(GeneratorLogicTest, OutcomeEndsItsBunchAndDisposesItsTruth) {
  (void)tick(0.0);
  const GeneratorEvents events = logic().on_outcome(outcome_of(1));
  EXPECT_THAT(log_text(events), Contains(HasSubstr("\"outcome\" bunch_id=1 status=")));
  const std::vector<EndedBunch> ended = events_of<EndedBunch>(events);
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].bunch_id, 1u);
  const std::vector<TruthDisposal> disposed = events_of<TruthDisposal>(events);
  ASSERT_EQ(disposed.size(), 1u);
  EXPECT_EQ(disposed[0].bunch_id, 1u);
  EXPECT_EQ(logic().pending(), 0u);
  EXPECT_EQ(logic().ended(), 1u);
}

TEST_F(GeneratorLogicTest, BunchPastTheOutcomeTimeoutTimesOutAndDegradesTheService) {
  settings_.outcome_timeout_s = 5.0;
  (void)tick(0.0);
  EXPECT_THAT(events_of<StateChange>(tick(4.9)), IsEmpty());
  const GeneratorEvents late = tick(5.0);
  EXPECT_THAT(counters_added(late), Contains("outcomes.timed_out"));
  EXPECT_THAT(log_text(late), Contains(HasSubstr("\"outcome timed out\" bunch_id=1")));
  const std::vector<StateChange> states = events_of<StateChange>(late);
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].state, datethin_SERVICE_DEGRADED);
}

TEST_F(GeneratorLogicTest, BatchStopsWithExitZeroWhenEveryOutcomeArrived) {
  settings_.count = 2;
  (void)tick(0.0);
  (void)tick(0.5);
  EXPECT_THAT(events_of<Stop>(logic().on_outcome(outcome_of(1))), IsEmpty());
  const GeneratorEvents last = logic().on_outcome(outcome_of(2));
  EXPECT_THAT(events_of<Stop>(last), testing::SizeIs(1));
  EXPECT_THAT(log_text(last), Contains(HasSubstr("\"all outcomes arrived\" bunches=2")));
  EXPECT_TRUE(logic().finished());
  EXPECT_EQ(logic().exit_code(), datethin::runtime::kExitOk);
  EXPECT_FALSE(logic().pending_on_stop().has_value());
}

TEST_F(GeneratorLogicTest, BatchStopsWithOutcomesMissingWhenOneTimedOut) {
  settings_.count = 2;
  settings_.outcome_timeout_s = 5.0;
  (void)tick(0.0);
  (void)tick(0.5);
  (void)logic().on_outcome(outcome_of(1));
  EXPECT_THAT(events_of<Stop>(tick(5.4)), IsEmpty());
  const GeneratorEvents last = tick(5.5);
  EXPECT_THAT(events_of<Stop>(last), testing::SizeIs(1));
  EXPECT_THAT(log_text(last), Contains(HasSubstr("outcomes missing after 5 s for bunch ids 2")));
  EXPECT_EQ(logic().exit_code(), kExitOutcomesMissing);
  EXPECT_THAT(tick(6.0), IsEmpty());  // finished: nothing more
}

TEST_F(GeneratorLogicTest, BatchWithABunchNotPublishedExitsWithFailure) {
  settings_.count = 1;
  (void)logic().tick(at(0.0), kReaders);
  EXPECT_THAT(log_text(logic().on_bunch_not_published(1, "BunchTruth write failed")),
              ElementsAre("bunch 1 not published: BunchTruth write failed"));
  const GeneratorEvents end = logic().end_tick();
  EXPECT_THAT(log_text(end), Contains(HasSubstr("\"bunches not published\" failed_ids=1")));
  EXPECT_THAT(events_of<Stop>(end), testing::SizeIs(1));
  EXPECT_EQ(logic().exit_code(), datethin::runtime::kExitFailure);
}

TEST_F(GeneratorLogicTest, StoppedBeforeTheEndTheLogNamesThePendingBunches) {
  (void)tick(0.0);
  (void)tick(0.5);
  const auto line = logic().pending_on_stop();
  ASSERT_TRUE(line.has_value());
  EXPECT_THAT(line->text, HasSubstr("pending_ids=1,2 published=2 of=3"));
  EXPECT_EQ(logic().exit_code(), datethin::runtime::kExitOk);
}

TEST_F(GeneratorLogicTest, MixDrawOrderIsIndependentOfFailures) {
  settings_.whorl.reset();
  settings_.epoch.reset();
  settings_.count = 4;
  settings_.rate_hz = 1000.0;
  db::Engine reference = batch_mix_engine(settings_.seed);
  std::vector<std::pair<db::Whorl, db::Epoch>> expected;
  for (int i = 0; i < settings_.count; ++i) expected.push_back(draw_combination(reference));

  GeneratorEvents events = logic().tick(at(0.0), kReaders);
  (void)logic().on_bunch_not_published(1, "bunch too large");
  for (double t_s = 0.001; t_s < 0.01; t_s += 0.001) {
    const GeneratorEvents more = logic().tick(at(t_s), kReaders);
    events.insert(events.end(), more.begin(), more.end());
  }
  std::vector<std::pair<db::Whorl, db::Epoch>> drawn;
  for (const BunchOffer& o : events_of<BunchOffer>(events)) drawn.emplace_back(o.whorl, o.epoch);
  EXPECT_EQ(drawn, expected);
}

}  // namespace
