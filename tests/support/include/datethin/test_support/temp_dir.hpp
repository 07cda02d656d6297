#pragma once
// A fresh directory for one test, removed with it: unique under the system's temp folder (mkdtemp),
// so parallel tests and repeated runs never meet, and nothing is left behind. TempDirTest is the
// GoogleTest fixture that holds one.
#include <gtest/gtest.h>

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
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(std::string_view name) const {
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

class TempDirTest : public ::testing::Test {
 protected:
  TempDir temp_dir_;
};

}  // namespace datethin::test_support
