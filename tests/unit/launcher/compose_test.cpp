#include "compose.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace datethin::launcher;

TEST(Compose, TheShippedFileListsTheSixServices) {
  const auto services = load_compose(std::string(DATETHIN_SOURCE_DIR) + "/deploy/docker-compose.yml");
  std::vector<std::string> names;
  for (const auto& s : services) names.push_back(s.name);
  for (const char* expected : {"bunch-generator", "sensor-fusion", "meta-mapper", "tdmp-planner", "arm-sim", "recorder"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& s : services) EXPECT_EQ(s.command.front(), s.name) << "program name first";
}

TEST(Compose, CommandAsStringOrListAndRestartPolicies) {
  const auto services = parse_compose(R"(
services:
  a: {command: "recorder record --out x.db", restart: on-failure}
  b: {command: [arm-sim, --instance, arm-2], restart: always, environment: {FOO: bar}}
  c: {command: [tdmp-planner]}
)", "t.yml");
  ASSERT_EQ(services.size(), 3u);
  EXPECT_EQ(services[0].command, (std::vector<std::string>{"recorder", "record", "--out", "x.db"}));
  EXPECT_EQ(services[0].restart, RestartPolicy::OnFailure);
  EXPECT_EQ(services[1].restart, RestartPolicy::Always);
  EXPECT_EQ(services[1].environment.at("FOO"), "bar");
  EXPECT_EQ(services[2].restart, RestartPolicy::No);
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
  EXPECT_NE(message("services:\n  a: {restart: no}\n").find("bad.yml: service 'a': no command"), std::string::npos);
  EXPECT_NE(message("services:\n  a: {command: [x], restart: sometimes}\n").find("restart 'sometimes'"), std::string::npos);
  EXPECT_NE(message("nothing: here\n").find("no 'services'"), std::string::npos);
  EXPECT_NE(message("services: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_THROW(load_compose("/nonexistent.yml"), ComposeError);
}

TEST(RestartPolicy, DecidesByExit) {
  EXPECT_FALSE(should_restart(RestartPolicy::No, true, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::OnFailure, true, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::OnFailure, false, 3));
  EXPECT_FALSE(should_restart(RestartPolicy::OnFailure, false, 0));
  EXPECT_TRUE(should_restart(RestartPolicy::Always, false, 0));
}

TEST(Compose, SecureUriAppendsTheIdentityFragmentOrNamesWhatIsMissing) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("datethin-secure-uri-" + std::to_string(::getpid()));
  fs::create_directories(dir / "identities" / "sensor-fusion");
  std::ofstream(dir / "identities" / "sensor-fusion" / "security.xml") << "<CycloneDDS/>";
  EXPECT_EQ(secure_dds_uri("file:///x/loopback.xml", dir.string(), "sensor-fusion"),
            "file:///x/loopback.xml,file://" + (dir / "identities" / "sensor-fusion" / "security.xml").string());
  try {
    (void)secure_dds_uri("file:///x/loopback.xml", dir.string(), "arm-sim");
    ADD_FAILURE() << "a missing identity must be refused";
  } catch (const ComposeError& e) {
    EXPECT_NE(std::string(e.what()).find("no DDS Security identity for 'arm-sim'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("make-security.sh"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
