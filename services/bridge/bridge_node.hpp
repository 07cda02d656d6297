#pragma once
// The bridge's DDS wiring: a reader per contract topic, each sample's bytes to the WebSocket
// server's subscribers as they arrive (and as JSON on json/<Topic>), camera frames as JPEG with
// what perception found on them, the arm's tool paths as a scene, SimClock as the server's time,
// and once a second the messages dropped for slow clients as the service's drops. Clients may
// publish SafetyStop and TaskCancel when allowed.

#include "bridge_server.hpp"
#include "live_views.hpp"

#include "datethin/dds/node.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/dds/sample.hpp"
#include "datethin/runtime/config.hpp"

#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <variant>
#include <vector>

namespace datethin::bridge {

[[nodiscard]] runtime::ConfigSchema config_schema();
[[nodiscard]] ServerOptions server_options(const runtime::Config& config);
// The topics clients may publish on when publishing is allowed.
[[nodiscard]] std::set<std::string> publishable_topics();
// Lowers the calling thread's CPU priority to the config's `nice` before the bridge starts its
// threads: the JPEG encoding and JSON conversion never compete on equal terms with the stack.
void yield_cpu(const runtime::Config& config, spdlog::logger& log);

class BridgeNode {
 public:
  // Listens as `options` say (throws std::runtime_error when it cannot).
  BridgeNode(dds::ServiceNode& node, const ServerOptions& options);

 private:
  // What LiveViews makes of a topic's samples (decided once per topic, not per sample).
  enum class View { none, camera, task, cut, plan, arm, clock };
  // One contract topic: its reader, its CDR channel and its JSON twin (0: none).
  struct Topic {
    const dds::TopicTypeInfo* type = nullptr;
    std::unique_ptr<dds::RawReader> reader;
    std::uint32_t cdr_channel = 0, json_channel = 0;
    bool retained = false;  // transient-local: late subscribers get the newest per instance
    View view = View::none;
  };
  // The newest sample of each instance of a transient-local topic, bounded.
  struct Retained {
    std::map<dds_instance_handle_t, std::uint64_t> order_of;  // instance -> arrival order
    std::map<std::uint64_t, std::pair<dds_instance_handle_t, Replay>> by_order;
    std::size_t bytes = 0;
  };

  void on_sample(const Topic& topic, const dds::RawSample& s);
  void retain(const Topic& topic, const dds::RawSample& s, std::uint64_t now_ns);
  std::vector<Replay> replay(std::uint32_t channel_id);  // the I/O thread
  // Whether anyone subscribed to a LiveViews topic, advertising it when it is new.
  bool wanted(const std::string& topic, const foxglove::Schema& schema);
  void publish_derived(const LiveMessage& m, std::uint64_t now_ns);
  std::string on_client_message(const ClientChannel& channel,
                                const std::vector<std::uint8_t>& payload);  // the I/O thread
  void publish_client_samples();

  dds::ServiceNode& node_;
  std::vector<Topic> topics_;
  LiveViews views_;
  const Wanted wanted_ = [this](const std::string& t, const foxglove::Schema& s) {
    return wanted(t, s);
  };
  std::map<std::string, std::uint32_t> derived_channels_;  // by topic
  std::uint32_t next_channel_ = 1;
  std::map<std::string, std::uint64_t> dropped_;  // per topic, since the last report

  std::mutex retained_mutex_;
  std::map<std::uint32_t, Retained> retained_;  // by CDR channel
  std::uint64_t arrivals_ = 0;

  using ClientSample =
      std::variant<dds::Owned<datethin_SafetyStop>, dds::Owned<datethin_TaskCancel>>;
  std::mutex client_mutex_;
  std::deque<ClientSample> client_samples_;
  std::atomic<std::uint64_t> client_rejected_{0};
  std::string last_client_error_;
  const dds::Writer<datethin_SafetyStop>* safety_stop_writer_ = nullptr;  // when publishing is on
  const dds::Writer<datethin_TaskCancel>* task_cancel_writer_ = nullptr;

  std::unique_ptr<Server> server_;
};

}  // namespace datethin::bridge
