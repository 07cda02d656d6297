// Fuzz target: a typical-trajectory CSV (common/motion/data/*.csv), parsed and resampled the way
// the planner uses it.
#include "fuzz_support.hpp"

#include "datethin/motion/typical_trajectory.hpp"

#include <cmath>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace datethin;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const motion::TypicalTrajectory t = motion::parse_typical_trajectory(text, "fuzz.csv");
    fuzz::require(t.size() >= 3 && t.time_s.front() == 0.0,
                  "a loaded trajectory starts at 0 with >= 3 samples");
    const motion::TypicalTrajectory u = t.resampled_uniform(50);
    for (const auto& p : u.position_m) fuzz::require(p.allFinite(), "resampling stays finite");
    fuzz::note("loaded " + std::to_string(t.size()) + " samples");
  } catch (const motion::TypicalTrajectoryError& e) {
    fuzz::note(e.what());
    fuzz::require(std::string(e.what()).find("fuzz.csv") != std::string::npos,
                  "errors name the file");
  }
  return 0;
}
