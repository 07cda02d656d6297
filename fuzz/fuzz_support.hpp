#pragma once
// Helpers shared by the fuzz targets: a per-process scratch directory for loaders that only take
// paths, and a small reader that takes fields off the front of the fuzzer's input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>

namespace datethin::fuzz {

/// A scratch directory made once per process (under $TMPDIR, which run_fuzzer.sh points at its
/// own temporary directory) and removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "datethin-fuzz.XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(scratch_dir()); });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

inline void write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) std::abort();  // the harness, not the code under test, failed
}

/// Takes fixed-size fields off the front of the input; missing bytes read as zero.
class InputReader {
 public:
  InputReader(const std::uint8_t* data, std::size_t size) : bytes_(data, size) {}
  std::uint8_t u8() { return take(1) ? bytes_[pos_ - 1] : 0; }
  std::uint16_t u16() {
    const std::uint16_t lo = u8();
    return static_cast<std::uint16_t>(lo | (static_cast<std::uint16_t>(u8()) << 8U));
  }
  std::span<const std::uint8_t> rest() const { return bytes_.subspan(pos_); }

 private:
  bool take(std::size_t n) {
    if (pos_ + n > bytes_.size()) {
      pos_ = bytes_.size();
      return false;
    }
    pos_ += n;
    return true;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

/// DATETHIN_FUZZ_VERBOSE=1 prints what each input came to (running a target on chosen files).
inline void note(const std::string& what) {
  static const bool verbose = std::getenv("DATETHIN_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s\n", what.c_str());
}

/// Stops the run (libFuzzer reports it as a crash with the input) when a property does not hold.
inline void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz property violated: %s\n", what);
    std::abort();
  }
}

}  // namespace datethin::fuzz
