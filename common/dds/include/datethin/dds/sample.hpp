#pragma once
// Ownership of generated C samples. A generated struct may hold sequences whose buffers Cyclone
// allocates (`_release == true`); Owned<T> frees them when it goes away. Sequences that only view
// memory the caller owns keep `_release == false` and are never freed here.

#include "datethin/dds/topics.hpp"

#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace datethin::dds {

template <class Seq>
concept DdsSequence = requires(Seq s) {
  s._maximum;
  s._length;
  s._buffer;
  s._release;
};

template <DdsSequence Seq>
using SequenceElement = std::remove_pointer_t<decltype(Seq{}._buffer)>;

template <DdsSequence Seq>
std::span<SequenceElement<Seq>> view(Seq& seq) {
  return {seq._buffer, seq._length};
}
template <DdsSequence Seq>
std::span<const SequenceElement<Seq>> view(const Seq& seq) {
  return {seq._buffer, seq._length};
}

// Points `seq` at caller-owned memory for writing; nothing is copied or freed.
template <DdsSequence Seq>
void borrow(Seq& seq, SequenceElement<Seq>* data, std::size_t count) {
  seq._buffer = data;
  seq._length = seq._maximum = static_cast<std::uint32_t>(count);
  seq._release = false;
}

// Gives `seq` its own zeroed buffer of `count` elements (freed by Owned<T> / dds_sample_free).
// Any buffer it owned before is freed first.
template <DdsSequence Seq>
std::span<SequenceElement<Seq>> allocate(Seq& seq, std::size_t count) {
  using E = SequenceElement<Seq>;
  if (seq._release && seq._buffer != nullptr) dds_free(seq._buffer);
  seq._buffer = count ? static_cast<E*>(dds_alloc(count * sizeof(E))) : nullptr;
  if (count) std::memset(static_cast<void*>(seq._buffer), 0, count * sizeof(E));
  seq._length = seq._maximum = static_cast<std::uint32_t>(count);
  seq._release = true;
  return {seq._buffer, count};
}

// Copies into a bounded IDL string (char[N]); returns false and truncates when it does not fit.
template <std::size_t N>
bool set_string(char (&field)[N], std::string_view value) {
  const std::size_t n = std::min(value.size(), N - 1);
  std::memcpy(field, value.data(), n);
  field[n] = '\0';
  return value.size() <= N - 1;
}

template <std::size_t N>
std::string_view get_string(const char (&field)[N]) {
  return {field, ::strnlen(field, N)};
}

template <TopicType T>
class Owned {
 public:
  Owned() { std::memset(static_cast<void*>(&value_), 0, sizeof(T)); }
  Owned(const Owned&) = delete;
  Owned& operator=(const Owned&) = delete;
  Owned(Owned&& other) noexcept : borrowed_from_(std::move(other.borrowed_from_)) {
    std::memcpy(static_cast<void*>(&value_), &other.value_, sizeof(T));
    std::memset(static_cast<void*>(&other.value_), 0, sizeof(T));
  }
  Owned& operator=(Owned&& other) noexcept {
    if (this != &other) {
      release();
      std::memcpy(static_cast<void*>(&value_), &other.value_, sizeof(T));
      std::memset(static_cast<void*>(&other.value_), 0, sizeof(T));
      borrowed_from_ = std::move(other.borrowed_from_);
    }
    return *this;
  }
  ~Owned() { release(); }

  T& operator*() { return value_; }
  const T& operator*() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T* get() { return &value_; }
  const T* get() const { return &value_; }

  /// Memory that borrowed sequences of the sample point into (a received CameraFrame's pixels,
  /// in_place.hpp): held as long as the sample, and moved with it.
  void keep_alive(std::shared_ptr<const void> memory) { borrowed_from_ = std::move(memory); }
  [[nodiscard]] bool borrows() const { return borrowed_from_ != nullptr; }

 private:
  void release() {
    dds_sample_free(&value_, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
    std::memset(static_cast<void*>(&value_), 0, sizeof(T));
    borrowed_from_.reset();  // after the sample: nothing points into it any more
  }
  T value_;
  std::shared_ptr<const void> borrowed_from_;
};

template <TopicType T>
struct Received {
  Owned<T> data;
  dds_sample_info_t info{};
  [[nodiscard]] bool valid() const { return info.valid_data; }
};

}  // namespace datethin::dds
