// Fuzz target: JSON to topic samples (common/dds json.hpp), what datethin-topic and the tests
// feed in. Input layout: one byte choosing the topic type (index into topic_types(), modulo their
// count), then the JSON text. An accepted sample must survive JSON -> sample -> JSON and
// sample -> CDR bytes -> sample unchanged.
#include "fuzz_support.hpp"

#include "datethin/dds/json.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace datethin;
  if (size == 0) return 0;
  const auto types = dds::topic_types();
  const dds::TopicTypeInfo& type = types[data[0] % types.size()];
  const nlohmann::json j = nlohmann::json::parse(data + 1, data + size, nullptr, false);
  if (j.is_discarded()) return 0;

  dds::ErasedSample sample(type);
  try {
    type.from_json(j, sample.get());
  } catch (const dds::JsonError& e) {
    fuzz::note(e.what());
    fuzz::require(std::string(e.what()).find("field '") == 0, "errors name the field");
    return 0;
  }
  const nlohmann::json once = type.to_json(sample.get());

  dds::ErasedSample again(type);
  type.from_json(once, again.get());  // must not throw: it is our own output
  fuzz::require(type.to_json(again.get()) == once, "JSON -> sample -> JSON is stable");

  const std::vector<std::uint8_t> bytes = dds::serialize_sample(type, sample.get());
  dds::ErasedSample decoded(type);
  fuzz::require(dds::deserialize_sample(type, bytes, decoded.get()),
                "our own CDR bytes deserialize");
  fuzz::require(type.to_json(decoded.get()) == once, "sample -> CDR -> sample is stable");
  fuzz::note("accepted as " + std::string(type.name));
  return 0;
}
