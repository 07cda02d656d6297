// Bad ThrowRequest samples: refused with a reason that names the problem, counted, and the next
// good sample gives the normal output (kit/bad_input.hpp).
#include "bad_input.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/test_support/temp_dir.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "task_samples.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

TEST(BadInput, ThrowRequest) {
  DomainLease domain;
  const datethin::test_support::TempDir temp("datethin-bad-throw");
  const std::filesystem::path& dir = temp.path();
  std::filesystem::create_directories(dir / "models");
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
}
