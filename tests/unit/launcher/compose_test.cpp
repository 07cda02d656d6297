#include "compose.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace datethin::launcher;

TEST(Compose, TheShippedFileListsTheSixServices) {
  const auto services =
      load_compose(std::string(DATETHIN_SOURCE_DIR) + "/deploy/docker-compose.yml");
  std::vector<std::string> names;
  for (const auto& s : services) names.push_back(s.name);
  for (const char* expected :
       {"bunch-generator", "sensor-fusion", "meta-mapper", "tdmp-planner", "arm-sim", "recorder"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& s : services) {
    if (s.profiles.empty()) {
      EXPECT_EQ(s.command.front(), s.name) << "program name first";
    }
  }
}

TEST(Compose, TheBridgeStartsOnlyInItsProfile) {
  const auto services =
      load_compose(std::string(DATETHIN_SOURCE_DIR) + "/deploy/docker-compose.yml");
  const auto bridge = std::find_if(services.begin(), services.end(),
                                   [](const auto& s) { return s.name == "bridge"; });
  ASSERT_NE(bridge, services.end());
  EXPECT_EQ(bridge->command.front(), "datethin-bridge");
  EXPECT_THAT(bridge->profiles, testing::ElementsAre("live"));
}

TEST(Compose, ProfilesAreAList) {
  const auto services =
      parse_compose("services:\n  a: {command: [x], profiles: [live, debug]}\n", "t.yml");
  EXPECT_THAT(services.at(0).profiles, testing::ElementsAre("live", "debug"));
  EXPECT_THROW(parse_compose("services:\n  a: {command: [x], profiles: live}\n", "t.yml"),
               ComposeError);
}

TEST(Compose, CommandAsStringOrListAndRestartPolicies) {
  const auto services = parse_compose(R"(
services:
  a: {command: "recorder record --out x.db", restart: on-failure}
  b: {command: [arm-sim, --instance, arm-2], restart: always, environment: {FOO: bar}}
  c: {command: [tdmp-planner]}
)",
                                      "t.yml");
  ASSERT_EQ(services.size(), 3u);
  EXPECT_EQ(services[0].command, (std::vector<std::string>{"recorder", "record", "--out", "x.db"}));
  EXPECT_EQ(services[0].restart, RestartPolicy::on_failure);
  EXPECT_EQ(services[1].restart, RestartPolicy::always);
  EXPECT_EQ(services[1].environment.at("FOO"), "bar");
  EXPECT_EQ(services[2].restart, RestartPolicy::no);
}

TEST(Compose, ErrorsNameFileAndService) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_compose(text, "bad.yml");
    } catch (const ComposeError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message("services:\n  a: {restart: no}\n"),
              testing::HasSubstr("bad.yml: service 'a': no command"));
  EXPECT_THAT(message("services:\n  a: {command: [x], restart: sometimes}\n"),
              testing::HasSubstr("restart 'sometimes'"));
  EXPECT_THAT(message("nothing: here\n"), testing::HasSubstr("no 'services'"));
  EXPECT_THAT(message("services: [unclosed\n"), testing::HasSubstr("not valid YAML"));
  EXPECT_THROW(load_compose("/nonexistent.yml"), ComposeError);
}

TEST(Compose, RestartArgumentsAndFinalExitCodes) {
  const auto services = parse_compose(R"(
services:
  gen: {command: [bunch-generator], restart: on-failure, x-restart-args: [--resume-since, "{first_start_wall_ns}"],
        x-final-exit-codes: [2, 3]}
  rec: {command: [recorder]}
)",
                                      "t.yml");
  ASSERT_EQ(services.size(), 2u);
  EXPECT_EQ(restart_arguments(services[0], 1234),
            (std::vector<std::string>{"--resume-since", "1234"}));
  EXPECT_EQ(services[0].final_exit_codes, (std::vector<int>{2, 3}));
  EXPECT_TRUE(restart_arguments(services[1], 1234).empty());
  EXPECT_TRUE(services[1].final_exit_codes.empty());
}

TEST(RestartPolicy, DecidesByExit) {
  EXPECT_FALSE(should_restart(RestartPolicy::no, true, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::on_failure, true, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::on_failure, false, 3));
  EXPECT_FALSE(should_restart(RestartPolicy::on_failure, false, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::always, false, 0));
}

// Scale-out: replicas named NAME-K with their x-replica-args, planner and arm counts tied.
TEST(Compose, ReplicasGetTheirPartitionAndPairing) {
  const auto services = parse_compose(R"(
services:
  fusion: {command: [sensor-fusion], x-replica-args: [--instance, "f-{k}", --partition, "{k}/{n}"]}
  planner: {command: [tdmp-planner], x-replica-args: [--set, "arm_id=arm-{k}"], x-scale-with: arm}
  arm: {command: [arm-sim, --instance, arm-1], x-replica-args: [--instance, "arm-{k}"]}
  recorder: {command: [recorder]}
)",
                                      "t.yml");
  const auto one = expand_replicas(services, {});
  ASSERT_EQ(one.size(), 4u);
  EXPECT_EQ(one[0].command, (std::vector<std::string>{"sensor-fusion"}))
      << "one instance: the command as written";

  const auto three = expand_replicas(services, {{"fusion", 3}, {"planner", 2}, {"arm", 2}});
  ASSERT_EQ(three.size(), 8u);
  EXPECT_EQ(three[0].name, "fusion-1");
  EXPECT_EQ(three[2].command,
            (std::vector<std::string>{"sensor-fusion", "--instance", "f-3", "--partition", "3/3"}));
  EXPECT_EQ(three[2].base_name, "fusion");
  EXPECT_EQ(three[4].command, (std::vector<std::string>{"tdmp-planner", "--set", "arm_id=arm-2"}));
  EXPECT_EQ(three[6].command,
            (std::vector<std::string>{"arm-sim", "--instance", "arm-1", "--instance", "arm-2"}));
  EXPECT_EQ(three[7].name, "recorder");
}

TEST(Compose, ScaleErrorsSayWhatIsWrong) {
  const auto services = parse_compose(R"(
services:
  planner: {command: [tdmp-planner], x-replica-args: [--set, "arm_id=arm-{k}"], x-scale-with: arm}
  arm: {command: [arm-sim], x-replica-args: [--instance, "arm-{k}"]}
  recorder: {command: [recorder]}
)",
                                      "t.yml");
  const auto message = [&](const std::map<std::string, int>& counts) {
    try {
      expand_replicas(services, counts);
    } catch (const ComposeError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message({{"recorder", 2}}), testing::HasSubstr("does not scale out"));
  EXPECT_THAT(message({{"nobody", 2}}), testing::HasSubstr("no such service"));
  EXPECT_THAT(message({{"arm", 0}}), testing::HasSubstr("1 to 64"));
  EXPECT_THAT(message({{"planner", 3}}), testing::HasSubstr("give both the same count"));
  EXPECT_EQ(message({{"planner", 3}, {"arm", 3}}), "");
}

TEST(Compose, TheShippedStagesScaleOut) {
  const auto services =
      load_compose(std::string(DATETHIN_SOURCE_DIR) + "/deploy/docker-compose.yml");
  const auto scaled = expand_replicas(
      services, {{"sensor-fusion", 3}, {"meta-mapper", 3}, {"tdmp-planner", 3}, {"arm-sim", 3}});
  int partitioned = 0;
  for (const auto& s : scaled) {
    const auto& c = s.command;
    if (std::find(c.begin(), c.end(), "--partition") != c.end()) ++partitioned;
  }
  EXPECT_EQ(partitioned, 9)
      << "three instances of fusion, mapper and planner, each with its partition";
  EXPECT_EQ(scaled.size(), services.size() + 8);
}

TEST(Compose, SecureUriAppendsTheIdentityFragmentOrNamesWhatIsMissing) {
  namespace fs = std::filesystem;
  const datethin::test_support::TempDir temp("datethin-secure-uri");
  const fs::path& dir = temp.path();
  fs::create_directories(dir / "identities" / "sensor-fusion");
  std::ofstream(dir / "identities" / "sensor-fusion" / "security.xml") << "<CycloneDDS/>";
  EXPECT_EQ(secure_dds_uri("file:///x/loopback.xml", dir.string(), "sensor-fusion"),
            "file:///x/loopback.xml,file://" +
                (dir / "identities" / "sensor-fusion" / "security.xml").string());
  try {
    (void)secure_dds_uri("file:///x/loopback.xml", dir.string(), "arm-sim");
    ADD_FAILURE() << "a missing identity must be refused";
  } catch (const ComposeError& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr("no DDS Security identity for 'arm-sim'"))
        << e.what();
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr("make-security.sh")) << e.what();
  }
}
