#pragma once
// What the dds library's serialized-sample code shares (raw.cpp, in_place.cpp): the encapsulation
// these types travel in, and one reference to a received sample's serialized form.

#include <dds/ddsi/ddsi_serdata.h>

#include <cstdint>
#include <utility>

namespace datethin::dds::detail {

inline constexpr std::uint8_t kCdrLe[4] = {0x00, 0x01, 0x00,
                                           0x00};  // encapsulation: CDR, little-endian
inline constexpr std::uint32_t kXcdr1 = 1;

// Released on scope exit.
class SerdataRef {
 public:
  explicit SerdataRef(ddsi_serdata* data) : data_(data) {}
  ~SerdataRef() {
    if (data_ != nullptr) ddsi_serdata_unref(data_);
  }
  SerdataRef(const SerdataRef&) = delete;
  SerdataRef& operator=(const SerdataRef&) = delete;
  SerdataRef(SerdataRef&& other) noexcept : data_(std::exchange(other.data_, nullptr)) {}
  SerdataRef& operator=(SerdataRef&&) = delete;
  [[nodiscard]] ddsi_serdata* get() const { return data_; }

 private:
  ddsi_serdata* data_;
};

}  // namespace datethin::dds::detail
