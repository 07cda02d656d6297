#pragma once
// Typed topics, writers and readers over the generated descriptors, with the QoS of topics.hpp.

#include "datethin/dds/entity.hpp"
#include "datethin/dds/in_place.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/dds/topics.hpp"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace datethin::dds {

// Waits until `entity`'s status `mask` is raised and `done()` holds, or the deadline passes.
// Returns done() at the end. Used for matched counts: no blind sleeps.
template <class Done>
bool wait_for_status(dds_entity_t entity, uint32_t mask, Done done,
                     std::chrono::nanoseconds timeout);

template <TopicType T>
class Topic {
 public:
  explicit Topic(const Participant& participant, const std::string& name = TopicTraits<T>::name)
      : entity_(check_entity(
            dds_create_topic(participant.handle(), TopicTraits<T>::descriptor(), name.c_str(),
                             topic_qos(TopicTraits<T>::profile).get(), nullptr),
            "create topic")) {}
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Entity entity_;
};

template <TopicType T>
class Writer {
 public:
  explicit Writer(const Participant& participant,
                  const Qos& qos = writer_qos(TopicTraits<T>::profile),
                  WriterPolicy policy = default_writer_policy<T>())
      : policy_(policy),
        topic_(participant),
        entity_(check_entity(
            dds_create_writer(participant.handle(), topic_.handle(), qos.get(), nullptr),
            "create writer")) {}

  void write(const T& sample) const { check(dds_write(entity_.handle(), &sample), "write"); }
  // Removes the instance keyed by `sample` from the writer's history (bounded memory).
  void dispose(const T& sample) const { check(dds_dispose(entity_.handle(), &sample), "dispose"); }
  void unregister(const T& sample) const {
    check(dds_unregister_instance(entity_.handle(), &sample), "unregister instance");
  }

  [[nodiscard]] std::uint32_t matched() const {
    dds_publication_matched_status_t st{};
    check(dds_get_publication_matched_status(entity_.handle(), &st), "publication matched status");
    return st.current_count;
  }
  bool wait_for_matched(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return wait_for_status(
        entity_.handle(), DDS_PUBLICATION_MATCHED_STATUS, [&] { return matched() >= count; },
        timeout);
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] const WriterPolicy& policy() const { return policy_; }

 private:
  WriterPolicy policy_;
  Topic<T> topic_;
  Entity entity_;
};

template <TopicType T>
class Reader {
 public:
  explicit Reader(const Participant& participant,
                  const Qos& qos = reader_qos(TopicTraits<T>::profile))
      : topic_(participant),
        entity_(check_entity(
            dds_create_reader(participant.handle(), topic_.handle(), qos.get(), nullptr),
            "create reader")) {}

  // Takes up to `max` samples (valid data and instance-state notifications alike).
  // A CameraFrame's pixels stay in the received serialized form (in_place.hpp), which the
  // sample keeps alive.
  [[nodiscard]] std::vector<Received<T>> take(std::size_t max = 64) const {
    if constexpr (std::is_same_v<T, datethin_CameraFrame>) {
      return take_frames_in_place(entity_.handle(), max);
    } else {
      std::vector<Received<T>> out(max);
      std::vector<void*> buffers(max);
      std::vector<dds_sample_info_t> infos(max);
      for (std::size_t i = 0; i < max; ++i) buffers[i] = out[i].data.get();
      const dds_return_t n = check(
          dds_take(entity_.handle(), buffers.data(), infos.data(), max, static_cast<uint32_t>(max)),
          "take");
      out.resize(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < out.size(); ++i) out[i].info = infos[i];
      return out;
    }
  }

  [[nodiscard]] std::uint32_t matched() const {
    dds_subscription_matched_status_t st{};
    check(dds_get_subscription_matched_status(entity_.handle(), &st),
          "subscription matched status");
    return st.current_count;
  }
  bool wait_for_matched(std::uint32_t count, std::chrono::nanoseconds timeout) const {
    return wait_for_status(
        entity_.handle(), DDS_SUBSCRIPTION_MATCHED_STATUS, [&] { return matched() >= count; },
        timeout);
  }
  // Samples DDS itself lost or rejected since the last call (never silent).
  [[nodiscard]] std::uint32_t take_lost_count() const {
    dds_sample_lost_status_t st{};
    check(dds_get_sample_lost_status(entity_.handle(), &st), "sample lost status");
    return st.total_count_change;
  }
  [[nodiscard]] std::uint32_t take_rejected_count() const {
    dds_sample_rejected_status_t st{};
    check(dds_get_sample_rejected_status(entity_.handle(), &st), "sample rejected status");
    return st.total_count_change;
  }
  [[nodiscard]] std::uint32_t take_deadline_missed_count() const {
    dds_requested_deadline_missed_status_t st{};
    check(dds_get_requested_deadline_missed_status(entity_.handle(), &st),
          "deadline missed status");
    return st.total_count_change;
  }
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }

 private:
  Topic<T> topic_;
  Entity entity_;
};

template <class Done>
bool wait_for_status(dds_entity_t entity, uint32_t mask, Done done,
                     std::chrono::nanoseconds timeout) {
  if (done()) return true;
  const dds_entity_t participant = dds_get_participant(entity);
  Entity waitset(check_entity(dds_create_waitset(participant), "create waitset"));
  check(dds_set_status_mask(entity, mask), "set status mask");
  check(dds_waitset_attach(waitset.handle(), entity, entity), "attach to waitset");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) break;
    check(dds_waitset_wait(waitset.handle(), nullptr, 0, static_cast<dds_duration_t>(left.count())),
          "wait");
    uint32_t status = 0;
    (void)dds_take_status(entity, &status, mask);  // re-arm
  }
  (void)dds_waitset_detach(waitset.handle(), entity);
  return done();
}

}  // namespace datethin::dds
