#pragma once
// The quality bits of a perceived frame, shared by perception and the services that read
// TaskParameters (sensor-fusion sets them, meta-mapper refuses on them). Header only, no
// dependencies: the meta-mapper's logic uses it without linking the vision library.
#include <cstdint>

namespace datethin::vision {

/// Quality bits; the same values as QUALITY_* in idl/datethin.idl (the service checks this).
namespace quality {
inline constexpr std::uint32_t ok = 0;
inline constexpr std::uint32_t cut_by_border = 1;
inline constexpr std::uint32_t few_spikelet_pixels = 2;
inline constexpr std::uint32_t range_implausible = 4;
inline constexpr std::uint32_t no_sonar = 8;
inline constexpr std::uint32_t context_unknown = 16;
inline constexpr std::uint32_t first_fruitlet_unmeasured =
    32;  ///< FD could not be read from the frame
inline constexpr std::uint32_t axis_above_horizontal =
    64;  ///< the spikelets' axis points above the horizontal
}  // namespace quality

}  // namespace datethin::vision
