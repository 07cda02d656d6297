// Every program: --help exits 0 and says what it is.
#include "process.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace datethin::testkit;

namespace {
std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream s(list);
  for (std::string p; std::getline(s, p, ',');) out.push_back(p);
  return out;
}
std::vector<std::string> programs() {
  return split(DATETHIN_PROGRAMS);
}
std::vector<std::string> services() {
  return split(DATETHIN_SERVICES);
}
}  // namespace

TEST(Programs, HelpExitsZeroForEveryProgram) {
  DomainLease domain;
  for (const auto& p : programs()) {
    std::string out;
    const auto st =
        run_to_end(bin_path(p), {"--help"}, domain.id(), std::chrono::seconds(10), &out);
    EXPECT_TRUE(st.exited) << p;
    EXPECT_EQ(st.code, 0) << p;
    EXPECT_THAT(out, testing::HasSubstr("Usage")) << p << " printed: " << out;
    EXPECT_THAT(out, testing::HasSubstr("--domain")) << p;
  }
}

TEST(Programs, EveryProgramSaysTheProjectsVersion) {
  DomainLease domain;
  std::set<std::string> versions;
  for (const auto& p : programs()) {
    std::string out;
    const auto st =
        run_to_end(bin_path(p), {"--version"}, domain.id(), std::chrono::seconds(10), &out);
    EXPECT_EQ(st.code, 0) << p;
    EXPECT_THAT(out, testing::MatchesRegex("datethin [0-9]+\\.[0-9]+\\.[0-9]+\n")) << p;
    versions.insert(out);
  }
  EXPECT_EQ(versions.size(), 1u) << "one version for every program";
}

TEST(Programs, EveryServicesHelpShowsTheDefaults) {
  DomainLease domain;
  for (const auto& p : services()) {
    std::string out;
    (void)run_to_end(bin_path(p), {"--help"}, domain.id(), std::chrono::seconds(10), &out);
    EXPECT_THAT(out, testing::HasSubstr("=info")) << p << ": --log-level's default";
  }
}

TEST(Programs, UnknownOptionIsAUsageError) {
  DomainLease domain;
  for (const auto& p : programs()) {
    std::string err;
    const auto st = run_to_end(bin_path(p), {"--no-such-option"}, domain.id(),
                               std::chrono::seconds(10), nullptr, &err);
    EXPECT_TRUE(st.exited) << p;
    EXPECT_EQ(st.code, 2) << p << ": " << err;
  }
}

TEST(Programs, EveryServicesPrintedConfigLoadsBack) {
  DomainLease domain;
  const datethin::test_support::TempDir temp("datethin-config-round-trip");
  ASSERT_FALSE(services().empty());
  for (const auto& p : services()) {
    std::string printed, err;
    auto st = run_to_end(bin_path(p), {"--print-config"}, domain.id(), std::chrono::seconds(10),
                         &printed, &err);
    ASSERT_EQ(st.code, 0) << p << ": " << err;
    const auto file = temp / (p + ".json");
    std::ofstream(file) << printed;
    std::string again;
    st = run_to_end(bin_path(p), {"--config", file.string(), "--print-config"}, domain.id(),
                    std::chrono::seconds(10), &again, &err);
    EXPECT_EQ(st.code, 0) << p << " refused its own --print-config: " << err;
    EXPECT_EQ(again, printed) << p;
  }
}

TEST(Programs, EveryServicePrintsItsConfigAndNamesABadKey) {
  DomainLease domain;
  const datethin::test_support::TempDir temp("datethin-bad-key");
  const auto bad = temp / "bad.json";
  std::ofstream(bad) << R"({"no_such_key_anywhere": 1})";
  ASSERT_FALSE(services().empty());
  for (const auto& p : services()) {
    std::string out, err;
    auto st = run_to_end(bin_path(p), {"--print-config"}, domain.id(), std::chrono::seconds(10),
                         &out, &err);
    EXPECT_EQ(st.code, 0) << p << ": " << err;
    EXPECT_THAT(out, testing::HasSubstr("{")) << p;
    st = run_to_end(bin_path(p), {"--config", bad.string()}, domain.id(), std::chrono::seconds(10),
                    &out, &err);
    EXPECT_EQ(st.code, 2) << p;
    EXPECT_THAT(err, testing::HasSubstr("unknown key 'no_such_key_anywhere'")) << p << ": " << err;
  }
  std::filesystem::remove(bad);
}
