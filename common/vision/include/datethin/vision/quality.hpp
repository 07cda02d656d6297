#pragma once
// The quality bits of a perceived frame, shared by perception and the services that read
// TaskParameters (sensor-fusion sets them, meta-mapper refuses on them). Header only, no
// dependencies: the meta-mapper's logic uses it without linking the vision library.
#include <cstdint>

namespace datethin::vision {

/// Quality bits; the same values as QUALITY_* in idl/datethin.idl (the service checks this).
namespace quality {
inline constexpr std::uint32_t kOk = 0;
inline constexpr std::uint32_t kCutByBorder = 1;
inline constexpr std::uint32_t kFewSpikeletPixels = 2;
inline constexpr std::uint32_t kRangeImplausible = 4;
inline constexpr std::uint32_t kNoSonar = 8;
inline constexpr std::uint32_t kContextUnknown = 16;
inline constexpr std::uint32_t kFirstFruitletUnmeasured =
    32;  ///< FD could not be read from the frame
inline constexpr std::uint32_t kAxisAboveHorizontal =
    64;  ///< the spikelets' axis points above the horizontal
}  // namespace quality

}  // namespace datethin::vision
