// Every program: --help exits 0 and says what it is.
#include "process.hpp"

#include <gtest/gtest.h>

#include <sstream>

using namespace datethin::testkit;

namespace {
std::vector<std::string> programs() {
  std::vector<std::string> out;
  std::stringstream s(DATETHIN_PROGRAMS);
  for (std::string p; std::getline(s, p, ',');) out.push_back(p);
  return out;
}
}  // namespace

TEST(Programs, HelpExitsZeroForEveryProgram) {
  DomainLease domain;
  for (const auto& p : programs()) {
    std::string out;
    const auto st = run_to_end(bin_path(p), {"--help"}, domain.id(), std::chrono::seconds(10), &out);
    EXPECT_TRUE(st.exited) << p;
    EXPECT_EQ(st.code, 0) << p;
    EXPECT_NE(out.find("Usage"), std::string::npos) << p << " printed: " << out;
    EXPECT_NE(out.find("--domain"), std::string::npos) << p;
  }
}

TEST(Programs, UnknownOptionIsAUsageError) {
  DomainLease domain;
  for (const auto& p : programs()) {
    std::string err;
    const auto st = run_to_end(bin_path(p), {"--no-such-option"}, domain.id(), std::chrono::seconds(10), nullptr, &err);
    EXPECT_TRUE(st.exited) << p;
    EXPECT_EQ(st.code, 2) << p << ": " << err;
  }
}
