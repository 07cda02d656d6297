// Fuzz target: a recording file (common/recording, SQLite) read the way datethin-report and the
// recorder's replay read it: open, topics(), meta(), every sample in order, each sample's bytes
// decoded as its topic type (when the topic is known) and converted to JSON, once the recording's
// contract is this build's (dds::require_contract). The input is the file's bytes, written to a
// scratch directory (SQLite opens files by path).
#include "fuzz_support.hpp"

#include "datethin/dds/contract.hpp"
#include "datethin/dds/json.hpp"
#include "datethin/dds/raw.hpp"
#include "datethin/dds/registry.hpp"
#include "datethin/recording/recording.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace datethin;
  const auto path = fuzz::scratch_dir() / "fuzz.sqlite";
  for (const char* suffix : {"-wal", "-shm", "-journal"})
    std::filesystem::remove(path.string() + suffix);
  fuzz::write_file(path, {data, size});
  try {
    const recording::Reader reader(path.string());
    (void)reader.topics();
    (void)reader.meta("producer");
    (void)reader.file_size_bytes();
    try {
      dds::require_contract(reader, path.string());
    } catch (const dds::ContractError& e) {
      fuzz::note(e.what());
      fuzz::require(std::string(e.what()).find(path.string()) != std::string::npos,
                    "contract errors name the file");
      return 0;
    }
    std::size_t visited = 0;
    reader.for_each({}, 0, [&](const recording::Sample& s) {
      if (const auto* type = dds::find_topic_type(s.topic)) {
        dds::ErasedSample sample(*type);
        if (dds::deserialize_sample(*type, s.bytes, sample.get()))
          (void)type->to_json(sample.get());
      }
      return ++visited < 1000;
    });
    reader.for_each({"CameraFrame"}, 1'000'000, [](const recording::Sample&) { return true; });
    fuzz::note("read: " + std::to_string(visited) + " samples");
  } catch (const recording::RecordingError& e) {
    fuzz::note(e.what());
    fuzz::require(std::string(e.what()).find(path.string()) != std::string::npos,
                  "errors name the file");
  }
  return 0;
}
