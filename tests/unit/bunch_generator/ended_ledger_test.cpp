// The ended-bunches file a restarted generator resumes from
// (services/bunch-generator/ended_ledger.hpp).
#include "ended_ledger.hpp"

#include "datethin/test_support/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using datethin::generator::EndedLedger;

namespace {
class EndedLedgerTest : public datethin::test_support::TempDirTest {
 protected:
  [[nodiscard]] std::string temp_file(const std::string& name) const {
    return (temp_dir_ / name).string();
  }
};
std::string contents(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

TEST_F(EndedLedgerTest, AResumedBatchReadsTheBunchesEndedSinceItsFirstStart) {
  const std::string path = temp_file("resume.ended");
  {
    EndedLedger first_run(path, std::nullopt);
    first_run.record(3, 100);
    first_run.record(4, 200);
  }
  // A previous batch's line (before the first start) and a line a kill cut short are not this
  // batch's.
  std::ofstream(path, std::ios::app) << "9 50\n"
                                     << "12 3";
  EndedLedger resumed(path, std::int64_t{100});
  EXPECT_EQ(resumed.ended(), (std::set<std::uint64_t>{3, 4}));
  EXPECT_EQ(resumed.malformed_lines(), 1U);
  resumed.record(5, 300);
  EXPECT_EQ(resumed.ended(), (std::set<std::uint64_t>{3, 4, 5}));
  EndedLedger again(path, std::int64_t{100});  // a second restart sees the bunches of both runs
  EXPECT_EQ(again.ended(), (std::set<std::uint64_t>{3, 4, 5}));
}

TEST_F(EndedLedgerTest, AFreshBatchEmptiesTheFile) {
  const std::string path = temp_file("fresh.ended");
  { EndedLedger(path, std::nullopt).record(7, 1); }
  EXPECT_EQ(contents(path), "7 1\n");
  EndedLedger fresh(path, std::nullopt);
  EXPECT_TRUE(fresh.ended().empty());
  EXPECT_EQ(contents(path), "");
}

TEST_F(EndedLedgerTest, AFileThatCannotBeOpenedIsAnErrorNamingIt) {
  const std::string path = temp_file("no-such-dir") + "/x/y.ended";
  try {
    EndedLedger ledger(path, std::nullopt);
    FAIL() << "opened " << path;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()), testing::HasSubstr(path)) << e.what();
  }
}
