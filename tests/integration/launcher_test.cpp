// The launcher: starts the listed services with prefixed logs, restarts a killed one by policy,
// stops everything on SIGINT.
#include "process.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {
bool wait_for_text(Process& p, const std::string& needle, std::chrono::milliseconds timeout) {
  return wait_until([&] { return p.stdout_text().find(needle) != std::string::npos; }, timeout);
}
}  // namespace

TEST(Launcher, RestartsAKilledServiceAndStopsAllOnSigint) {
  DomainLease domain;
  const datethin::test_support::TempDir temp("datethin-launcher");
  const std::filesystem::path& dir = temp.path();
  const auto compose = dir / "compose.yml";
  std::ofstream(compose) << "services:\n"
                         << "  rec:\n    command: [recorder, record, --out, "
                         << (dir / "r.db").string() << "]\n    restart: on-failure\n";
  Process launcher(bin_path("datethin-launch"), {"--file", compose.string()}, domain.id());
  ASSERT_TRUE(wait_for_text(launcher, "SERVICE_RUNNING", 20s)) << launcher.stdout_text();
  EXPECT_THAT(launcher.stdout_text(), testing::HasSubstr("rec      | ts="))
      << "lines carry the service name";

  const std::regex started(R"(started rec \(pid (\d+)\))");
  std::smatch m;
  const std::string text = launcher.stdout_text();
  ASSERT_TRUE(std::regex_search(text, m, started));
  const pid_t child = std::stoi(m[1]);
  ASSERT_EQ(::kill(child, SIGKILL), 0);  // a child this test's launcher started
  ASSERT_TRUE(wait_for_text(launcher, "restarting rec", 10s)) << launcher.stdout_text();
  ASSERT_TRUE(wait_for_text(launcher, "(restart 1 of", 10s));
  // The restarted recorder writes a new file instead of overwriting the first one.
  (void)wait_until([&] { return std::filesystem::exists(dir / "r.1.db"); }, 20s);
  EXPECT_TRUE(std::filesystem::exists(dir / "r.db"));
  EXPECT_TRUE(std::filesystem::exists(dir / "r.1.db"));

  const auto st = launcher.stop(10000ms);
  EXPECT_TRUE(st.exited);
  EXPECT_EQ(st.code, 0) << launcher.stdout_text();
  EXPECT_THAT(launcher.stdout_text(), testing::HasSubstr("all services stopped"));
}

TEST(Launcher, UnknownServiceIsAUsageError) {
  DomainLease domain;
  std::string err;
  const auto st = run_to_end(bin_path("datethin-launch"), {"--only", "no-such-service"},
                             domain.id(), 10s, nullptr, &err);
  EXPECT_EQ(st.code, 2);
  EXPECT_THAT(err, testing::HasSubstr("no service 'no-such-service'"));
}
