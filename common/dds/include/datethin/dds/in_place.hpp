#pragma once
// CameraFrames taken with their pixels left where they arrived.
//
// Taking a 1280x960 frame as a typed sample copies its 3.7 MB out of the received serialized
// form, on the path from the camera to the plan. Here the frame's other fields are read from that
// form with the generated ops cut short before `pixels`, and `pixels` views the bytes where they
// lie (`_release` false: never freed with the sample). The IDL keeps `pixels` CameraFrame's last
// member, so its bytes close the serialized form; the sample (Owned::keep_alive) holds the form
// as long as it lives, moved or not. Reader<datethin_CameraFrame>::take goes through here.

#include "datethin/dds/sample.hpp"

#include <dds/dds.h>

#include <cstddef>
#include <vector>

namespace datethin::dds {

/// Up to `max` samples from a CameraFrame reader, as dds_take would give them, the pixels of each
/// valid one borrowed from its serialized form. A sample that cannot be read in place (another
/// encoding, a key-only notification) is deserialized, copied, as dds_take would.
std::vector<Received<datethin_CameraFrame>> take_frames_in_place(dds_entity_t reader,
                                                                 std::size_t max);

/// Whether CameraFrame's generated ops allow it (`pixels` its last member); when false every
/// take copies (a test asserts it is true).
[[nodiscard]] bool camera_frames_borrow_pixels();

}  // namespace datethin::dds
