// The ServiceNode owns the readers and writers a service makes through it: the service object may
// go before the node (every program's does, after run()) without taking its entities with it, so
// no callback or pending retirement depends on the order of the service's members.
#include "datethin/dds/node.hpp"
#include "process.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <optional>

using namespace datethin;
using namespace datethin::testkit;
using namespace std::chrono_literals;

namespace {

class ServiceNodeEndpoints : public testing::Test {
 protected:
  static dds::ServiceNode::Settings settings(std::uint32_t domain_id) {
    dds::ServiceNode::Settings s;
    s.options.service = "endpoint-test";
    s.options.domain_id = domain_id;
    s.options.log_level = "warn";
    return s;
  }

  DomainLease domain_;
  dds::ServiceNode node_{settings(domain_.id())};
  dds::Participant peer_{domain_.id()};
};

TEST_F(ServiceNodeEndpoints, AReaderOutlivesTheServiceObjectThatSubscribed) {
  {
    struct Service {
      int cancels = 0;
    } service;
    node_.subscribe<datethin_TaskCancel>([&service](const auto&) { ++service.cancels; });
  }
  const dds::Writer<datethin_TaskCancel> cancels(peer_);
  EXPECT_TRUE(cancels.wait_for_matched(1, 20s));
}

TEST_F(ServiceNodeEndpoints, ARetirementPendingAtStopIsCarriedOutAfterTheServiceObjectIsGone) {
  dds::Reader<datethin_Trajectory> trajectories(peer_);
  {
    const dds::Writer<datethin_Trajectory>& writer = node_.create_writer<datethin_Trajectory>();
    ASSERT_TRUE(writer.wait_for_matched(1, 20s));
    datethin_Trajectory t{};
    t.task_id = 5;
    t.revision = 1;
    t.kind = datethin_TASK_THINNING;
    ASSERT_TRUE(node_.publish(writer, t));
    node_.retire(writer, 5, std::chrono::hours(1),
                 dds::ServiceNode::Retire::dispose_and_unregister);
  }
  node_.stop();
  EXPECT_EQ(node_.run(), 0);
  std::optional<std::uint32_t> state;
  (void)wait_until(
      [&] {
        for (const auto& s : trajectories.take()) {
          if (s.data->task_id == 5) state = s.info.instance_state;
        }
        return state == DDS_IST_NOT_ALIVE_DISPOSED;
      },
      10s);
  EXPECT_EQ(state, DDS_IST_NOT_ALIVE_DISPOSED);
}

}  // namespace
