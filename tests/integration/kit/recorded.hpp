#pragma once
// Reading a recording back in a topic test: every sample of a known topic, decoded with the
// contract's CDR helpers (undecodable samples fail the test).
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/recording/recording.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

namespace datethin::testkit {

// Calls `on_sample(topic, sample)` for every recorded sample in recording order; `sample` points at
// the decoded type of `topic` (e.g. a datethin_TaskOutcome) and lives for the call only.
inline void for_each_recorded(
    const std::filesystem::path& db,
    const std::function<void(const std::string& topic, const void* sample)>& on_sample) {
  const recording::Reader file(db.string());
  file.for_each({}, 0, [&](const recording::Sample& s) {
    const auto* type = dds::find_topic_type(s.topic);
    if (type == nullptr) return true;
    dds::ErasedSample sample(*type);
    EXPECT_TRUE(dds::deserialize_sample(*type, s.bytes, sample.get())) << s.topic;
    on_sample(s.topic, sample.get());
    return true;
  });
}

}  // namespace datethin::testkit
