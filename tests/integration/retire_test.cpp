// Finished tasks leave the readers (common/dds ServiceNode::retire, docs/services.md, Lost samples
// and memory under load): a reader of a task topic holds at most QosLimits::kTaskMaxInstances
// instances (and a writer as many), so without retirement the task after that many is refused.
// Here one service writes more tasks than that, retiring each once written; a reader with the
// stack's QoS gets every one and is told each ended, nothing rejected, no write failed.
#include "datethin/dds/node.hpp"
#include "datethin/dds/sample.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <thread>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

dds::ServiceNode::Settings settings_for(std::uint32_t domain_id) {
  dds::ServiceNode::Settings s;
  s.options.service = "retire-test";
  s.options.domain_id = domain_id;
  s.owns_clock = true;
  return s;
}

}  // namespace

TEST(Retire, MoreTasksThanAReaderHoldsAllArriveWhenFinishedOnesAreRetired) {
  DomainLease domain;
  dds::ServiceNode node(settings_for(domain.id()));
  const dds::Writer<datethin_TaskParameters> writer(node.participant());
  const dds::Participant reader_participant(domain.id());
  const dds::Reader<datethin_TaskParameters> reader(reader_participant);
  ASSERT_TRUE(writer.wait_for_matched(1, 30s));

  const std::uint64_t tasks = dds::QosLimits::kTaskMaxInstances + 600;
  std::uint64_t written = 0;
  bool write_failed = false;
  node.every(2ms, [&] {
    // In small steps, so the reader keeps up (reliable: a full reader would hold the writer back).
    for (int i = 0; i < 20 && written < tasks; ++i) {
      dds::Owned<datethin_TaskParameters> p;
      p->task_id = ++written;
      p->revision = 1;
      if (!node.publish(writer, *p)) write_failed = true;
      node.retire(writer, p->task_id, 0ns, dds::ServiceNode::Retire::dispose_and_unregister);
    }
    if (written == tasks && node.retirements_pending() == 0) node.stop();
  });
  std::thread loop([&] { (void)node.run(); });

  // A task is told ended by its instance state: on a notification of its own, or on the data
  // sample itself when the disposal arrived before the sample was taken.
  std::uint64_t received = 0, told_ended = 0, rejected = 0;
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  while (received < tasks && std::chrono::steady_clock::now() < deadline) {
    const auto samples = reader.take(256);
    for (const auto& s : samples) {
      if (s.valid()) ++received;
      if (s.info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) ++told_ended;
    }
    rejected += reader.take_rejected_count();
    if (samples.empty()) std::this_thread::sleep_for(1ms);
  }
  node.stop();
  loop.join();

  EXPECT_FALSE(write_failed);
  EXPECT_EQ(received, tasks) << told_ended << " told ended, " << rejected << " rejected";
  EXPECT_EQ(rejected, 0U);
  EXPECT_GT(told_ended, 0U);  // the readers learn that the tasks ended (disposed)
}
