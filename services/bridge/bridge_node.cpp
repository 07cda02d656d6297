#include "bridge_node.hpp"

#include "datethin/dds/json.hpp"
#include "datethin/dds/topics.hpp"
#include "datethin/idl_text.hpp"
#include "datethin/runtime/clock.hpp"
#include "datethin/runtime/log.hpp"
#include "page_files.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace datethin::bridge {

runtime::ConfigSchema config_schema() {
  runtime::ConfigSchema s;
  s.string("bind_address", "127.0.0.1",
           "address the WebSocket server listens on (loopback unless set otherwise)");
  s.integer("port", 8765, "TCP port of the WebSocket server and the live page (0: any free port)",
            0, 65535);
  s.number("max_client_queue_mib", 16.0,
           "bytes waiting to be sent to one client; beyond it its messages are dropped, counted",
           0.1, 4096.0);
  s.boolean("allow_publish", false,
            "let clients publish SafetyStop and TaskCancel (nothing else, ever)");
  s.integer("nice", 10,
            "CPU niceness of the bridge's work (0: as the stack): a viewer yields the CPU to the "
            "stack it shows",
            0, 19);
  return s;
}

void yield_cpu(const runtime::Config& config, spdlog::logger& log) {
  const auto nice = static_cast<int>(config.integer("nice"));
  if (nice == 0) return;
  // This thread (the node's loop: frames to JPEG, samples to JSON) and the server's I/O thread,
  // which it starts; Linux takes a thread id as PRIO_PROCESS's who.
  if (::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice) != 0)
    log.warn("\"cannot lower the CPU priority\" nice={} error={}", nice, std::strerror(errno));
}

std::set<std::string> publishable_topics() {
  return {dds::TopicTraits<datethin_SafetyStop>::name, dds::TopicTraits<datethin_TaskCancel>::name};
}

ServerOptions server_options(const runtime::Config& config) {
  ServerOptions options;
  options.bind_address = config.string("bind_address");
  options.port = static_cast<std::uint16_t>(config.integer("port"));
  options.max_queued_bytes =
      static_cast<std::size_t>(config.number("max_client_queue_mib") * 1024.0 * 1024.0);
  if (config.boolean("allow_publish")) options.publishable_topics = publishable_topics();
  return options;
}

namespace {

// What a late subscriber gets of a transient-local topic: the newest sample of each instance, at
// most this many instances and bytes per topic (a bridge's memory stays flat however long it runs).
constexpr std::size_t kRetainedInstances = 256;
constexpr std::size_t kRetainedBytes = 4U << 20U;

bool transient_local(dds::QosProfile p) {
  return p == dds::QosProfile::task || p == dds::QosProfile::command ||
         p == dds::QosProfile::safety || p == dds::QosProfile::status;
}

std::vector<std::uint8_t> bytes_of(const std::string& text) {
  return {text.begin(), text.end()};
}

template <class T>
bool is(const dds::TopicTypeInfo& type) {
  return type.name == dds::TopicTraits<T>::name;
}

}  // namespace

BridgeNode::BridgeNode(dds::ServiceNode& node, const ServerOptions& options) : node_(node) {
  std::vector<Channel> channels;
  for (const dds::TopicTypeInfo& type : dds::topic_types()) {
    Topic t;
    t.type = &type;
    t.retained = transient_local(type.profile);
    t.view = is<datethin_CameraFrame>(type)      ? View::camera
             : is<datethin_TaskParameters>(type) ? View::task
             : is<datethin_MetaParameters>(type) ? View::cut
             : is<datethin_Trajectory>(type)     ? View::plan
             : is<datethin_ArmState>(type)       ? View::arm
             : is<datethin_SimClock>(type)       ? View::clock
                                                 : View::none;
    t.cdr_channel = next_channel_++;
    channels.push_back({.id = t.cdr_channel,
                        .topic = std::string(type.name),
                        .encoding = "cdr",
                        .schema_name = type.descriptor->m_typename,
                        .schema = std::string(kIdlText),
                        .schema_encoding = "omgidl"});
    topics_.push_back(std::move(t));
  }
  // JSON twins (the page reads these): every topic but the camera's, whose frames come as images.
  for (Topic& t : topics_) {
    if (is<datethin_CameraFrame>(*t.type)) continue;
    t.json_channel = next_channel_++;
    channels.push_back({.id = t.json_channel,
                        .topic = "json/" + std::string(t.type->name),
                        .encoding = "json",
                        .schema_name = t.type->descriptor->m_typename,
                        .schema = "",
                        .schema_encoding = "jsonschema"});
  }
  ServerHooks hooks;
  hooks.on_subscribe = [this](std::uint32_t channel) { return replay(channel); };
  hooks.on_client_message = [this](const ClientChannel& c, const std::vector<std::uint8_t>& p) {
    return on_client_message(c, p);
  };
  std::map<std::string, Page> pages;
  for (const PageFile& f : kPageFiles)
    pages[std::string(f.path)] = Page{std::string(f.content_type), std::string(f.body)};
  server_ = std::make_unique<Server>(options, channels, std::move(pages), std::move(hooks));

  for (Topic& t : topics_) {
    t.reader = std::make_unique<dds::RawReader>(node.participant(), *t.type);
    const Topic* topic = &t;
    node.watch(
        t.reader->handle(),
        [this, topic] {
          for (;;) {
            const auto samples = topic->reader->take(32);
            if (samples.empty()) return;
            for (const auto& s : samples) on_sample(*topic, s);
          }
        },
        [] {});
  }
  node.every(std::chrono::seconds(1), [this] {
    for (auto& [topic, n] : dropped_) {
      if (n == 0) continue;
      node_.drop(topic, n, "a client's send queue is full (a slow client; max_client_queue_mib)");
      node_.add_to_counter("client_queue_full." + topic, n);
      n = 0;
    }
    node_.set_counter("clients", server_->clients());
    if (const auto n = client_rejected_.exchange(0)) {
      std::lock_guard<std::mutex> lock(client_mutex_);
      for (std::uint64_t i = 0; i < n; ++i) node_.reject("client message", last_client_error_);
    }
  });
  if (!options.publishable_topics.empty()) {
    safety_stop_writer_ = &node.create_writer<datethin_SafetyStop>();
    task_cancel_writer_ = &node.create_writer<datethin_TaskCancel>();
    node.every(std::chrono::milliseconds(20), [this] { publish_client_samples(); });
  }
  node.log().info(
      "\"listening\" url=http://{}:{}/ websocket=ws://{}:{} subprotocol={} channels={} "
      "client_publish={}",
      options.bind_address, server_->port(), options.bind_address, server_->port(), kSubprotocol,
      channels.size(), options.publishable_topics.empty() ? "off" : "on");
}

void BridgeNode::on_sample(const Topic& topic, const dds::RawSample& s) {
  const auto now = static_cast<std::uint64_t>(runtime::wall_now_ns());
  const auto count = [&](std::size_t n) {
    if (n != 0) dropped_[std::string(topic.type->name)] += n;
  };
  count(server_->publish(topic.cdr_channel, now, s.bytes));
  if (topic.retained) retain(topic, s, now);

  const bool json = topic.json_channel != 0 && server_->subscribed(topic.json_channel);
  if (topic.view == View::none && !json) return;
  dds::ErasedSample sample(*topic.type);
  if (!dds::deserialize_sample(*topic.type, s.bytes, sample.get())) {
    node_.reject(topic.type->name, "malformed CDR bytes");
    return;
  }
  if (json)
    count(server_->publish(topic.json_channel, now,
                           bytes_of(topic.type->to_json(sample.get()).dump())));

  std::optional<LiveMessage> m;
  const void* p = sample.get();
  switch (topic.view) {
    case View::none:
      break;
    case View::camera:
      m = views_.on_frame(*static_cast<const datethin_CameraFrame*>(p), wanted_);
      break;
    case View::task:
      m = views_.on_task(*static_cast<const datethin_TaskParameters*>(p), wanted_);
      break;
    case View::cut:
      m = views_.on_meta(*static_cast<const datethin_MetaParameters*>(p), wanted_);
      break;
    case View::plan:
      views_.on_trajectory(*static_cast<const datethin_Trajectory*>(p));
      break;
    case View::arm:
      m = views_.on_arm_state(*static_cast<const datethin_ArmState*>(p), runtime::wall_now_ns(),
                              wanted_);
      break;
    case View::clock: {
      const auto t = static_cast<const datethin_SimClock*>(p)->sim_time_ns;
      server_->publish_time(static_cast<std::uint64_t>(std::max<std::int64_t>(t, 0)));
      break;
    }
  }
  if (m) publish_derived(*m, now);
}

bool BridgeNode::wanted(const std::string& topic, const foxglove::Schema& schema) {
  auto c = derived_channels_.find(topic);
  if (c == derived_channels_.end()) {
    c = derived_channels_.emplace(topic, next_channel_++).first;
    server_->add_channels({{.id = c->second,
                            .topic = topic,
                            .encoding = "json",
                            .schema_name = std::string(schema.name),
                            .schema = std::string(schema.text),
                            .schema_encoding = std::string(schema.encoding)}});
  }
  return server_->subscribed(c->second);
}

void BridgeNode::publish_derived(const LiveMessage& m, std::uint64_t now_ns) {
  const auto c = derived_channels_.find(m.topic);
  if (c == derived_channels_.end()) return;
  if (const auto n = server_->publish(c->second, now_ns, bytes_of(m.json)))
    dropped_[counter_name(m.topic)] += n;
}

void BridgeNode::retain(const Topic& topic, const dds::RawSample& s, std::uint64_t now_ns) {
  std::lock_guard<std::mutex> lock(retained_mutex_);
  Retained& r = retained_[topic.cdr_channel];
  const dds_instance_handle_t instance = s.info.instance_handle;
  if (const auto old = r.order_of.find(instance); old != r.order_of.end()) {
    r.bytes -= r.by_order[old->second].second.payload.size();
    r.by_order.erase(old->second);
  }
  r.order_of[instance] = ++arrivals_;
  r.by_order[arrivals_] = {instance, Replay{now_ns, s.bytes}};
  r.bytes += s.bytes.size();
  while (!r.by_order.empty() &&
         (r.by_order.size() > kRetainedInstances || r.bytes > kRetainedBytes)) {
    const auto oldest = r.by_order.begin();
    r.bytes -= oldest->second.second.payload.size();
    r.order_of.erase(oldest->second.first);
    r.by_order.erase(oldest);
  }
}

std::vector<Replay> BridgeNode::replay(std::uint32_t channel_id) {
  const Topic* topic = nullptr;
  bool json = false;
  for (const Topic& t : topics_) {
    if (t.cdr_channel == channel_id || t.json_channel == channel_id) {
      topic = &t;
      json = t.json_channel == channel_id;
    }
  }
  if (topic == nullptr || !topic->retained) return {};
  std::vector<Replay> out;
  {
    std::lock_guard<std::mutex> lock(retained_mutex_);
    const auto r = retained_.find(topic->cdr_channel);
    if (r == retained_.end()) return {};
    for (const auto& [order, entry] : r->second.by_order) out.push_back(entry.second);
  }
  if (!json) return out;
  for (Replay& r : out) {
    dds::ErasedSample sample(*topic->type);
    if (dds::deserialize_sample(*topic->type, r.payload, sample.get()))
      r.payload = bytes_of(topic->type->to_json(sample.get()).dump());
    else
      r.payload.clear();
  }
  std::erase_if(out, [](const Replay& r) { return r.payload.empty(); });
  return out;
}

namespace {

// The client's bytes (CDR or JSON, as its channel says) as a sample of T; throws with the reason.
template <class T>
dds::Owned<T> decode(const ClientChannel& channel, const std::vector<std::uint8_t>& payload) {
  const dds::TopicTypeInfo& type = *dds::find_topic_type(dds::TopicTraits<T>::name);
  dds::Owned<T> sample;
  if (channel.encoding == "cdr") {
    if (!dds::deserialize_sample(type, payload, sample.get()))
      throw std::invalid_argument("malformed CDR bytes");
    return sample;
  }
  const auto j = nlohmann::json::parse(payload.begin(), payload.end(), nullptr, false);
  if (j.is_discarded()) throw std::invalid_argument("not JSON");
  type.from_json(j, sample.get());
  return sample;
}

}  // namespace

std::string BridgeNode::on_client_message(const ClientChannel& channel,
                                          const std::vector<std::uint8_t>& payload) {
  try {
    ClientSample sample = channel.topic == dds::TopicTraits<datethin_SafetyStop>::name
                              ? ClientSample(decode<datethin_SafetyStop>(channel, payload))
                              : ClientSample(decode<datethin_TaskCancel>(channel, payload));
    std::lock_guard<std::mutex> lock(client_mutex_);
    client_samples_.push_back(std::move(sample));
    return {};
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(client_mutex_);
    last_client_error_ = channel.topic + " from a client: " + e.what();
    ++client_rejected_;
    return e.what();
  }
}

void BridgeNode::publish_client_samples() {
  std::deque<ClientSample> samples;
  {
    std::lock_guard<std::mutex> lock(client_mutex_);
    samples.swap(client_samples_);
  }
  for (ClientSample& s : samples) {
    std::visit(
        [this](auto& owned) {
          using T = std::remove_reference_t<decltype(*owned)>;
          if constexpr (std::is_same_v<T, datethin_SafetyStop>)
            node_.publish(*safety_stop_writer_, *owned);
          else
            node_.publish(*task_cancel_writer_, *owned);
          node_.add_to_counter("client_published." + std::string(dds::TopicTraits<T>::name));
        },
        s);
  }
}

}  // namespace datethin::bridge
