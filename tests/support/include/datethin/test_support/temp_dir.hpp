#pragma once
// A fresh directory for one test, removed with it: unique under the system's temp folder (mkdtemp),
// so parallel tests and repeated runs never meet, and nothing is left behind unless kept.
// TempDirTest is the GoogleTest fixture that holds one, and keeps it when the test failed (its
// files are what a person looks at next).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace datethin::test_support {

class TempDir {
 public:
  explicit TempDir(std::string_view prefix = "datethin-test") {
    std::string pattern =
        (std::filesystem::temp_directory_path() / (std::string(prefix) + "-XXXXXX")).string();
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    if (::mkdtemp(name.data()) == nullptr)
      throw std::runtime_error("TempDir: cannot make a directory like " + pattern);
    path_ = name.data();
  }
  ~TempDir() {
    if (kept_) return;
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  // Leaves the directory in place and says where it is.
  void keep() {
    if (!kept_) std::fprintf(stderr, "kept the test's files in %s\n", path_.c_str());
    kept_ = true;
  }
  // keep() when the running test has failed so far.
  void keep_if_failed() {
    if (::testing::Test::HasFailure()) keep();
  }
  [[nodiscard]] std::filesystem::path operator/(std::string_view name) const {
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
  bool kept_ = false;
};

class TempDirTest : public ::testing::Test {
 protected:
  void TearDown() override { temp_dir_.keep_if_failed(); }
  TempDir temp_dir_;
};

}  // namespace datethin::test_support
