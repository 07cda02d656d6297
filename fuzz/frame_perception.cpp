// Fuzz target: a CameraFrame's pixel bytes through decoding and perception, the path of
// sensor-fusion's FusionLogic::on_frame (decode_frame, check_intrinsics, perceive).
//
// Input layout: encoding (1 byte, 0..3 the IDL's order, 4 an unknown value), declared width and
// height (2 bytes each, little-endian), sonar (1 byte: 0 none, else a range of 0.2..5.3 m and a
// capture context), then
// the pixel bytes. Frames are limited to 256 x 256 so a run covers many of them.
#include "fuzz_support.hpp"

#include "datethin/vision/frame.hpp"
#include "datethin/vision/perception.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace datethin;
  fuzz::InputReader in(data, size);
  const auto encoding = static_cast<vision::Encoding>(in.u8() % 5);
  const int width_px = in.u16();
  const int height_px = in.u16();
  const std::uint8_t sonar = in.u8();
  const auto bytes = in.rest();

  const vision::FrameLimits limits{256, 256, 16};
  const vision::DecodedFrame decoded =
      vision::decode_frame({bytes, width_px, height_px, encoding}, limits);
  if (!decoded.ok()) {
    fuzz::note(decoded.error);
    fuzz::require(decoded.bgr.empty(), "a refused frame carries no image");
    return 0;
  }
  fuzz::require(decoded.bgr.type() == CV_8UC3 && decoded.bgr.cols == width_px &&
                    decoded.bgr.rows == height_px,
                "a decoded frame is bgr8 of the declared size");

  vision::PerceptionInput input;
  input.bgr = decoded.bgr;
  input.grey = decoded.was_mono;
  input.intrinsics = {static_cast<double>(width_px),
                      static_cast<double>(width_px),
                      width_px / 2.0,
                      height_px / 2.0,
                      {}};
  fuzz::require(vision::check_intrinsics(input.intrinsics, width_px, height_px).empty(),
                "plain intrinsics are usable");
  if (sonar != 0) {
    input.range = vision::RangeMeasurement{0.2 + sonar / 50.0};
    // The sonar byte also picks a capture context, so the calibrated paths run too.
    input.whorl = 1 + sonar % 3;
    input.epoch = 1 + (sonar / 3) % 3;
  }
  const vision::PerceptionResult result = vision::perceive(input);
  fuzz::note(std::string("perceived: found ") + (result.found ? "yes" : "no") + ", " +
             std::to_string(result.spikelet_pixels) + " spikelet pixels");
  if (result.found) {
    fuzz::require(std::isfinite(result.rectangle.along_axis_px) &&
                      std::isfinite(result.rectangle.across_axis_px),
                  "a found rectangle has finite sides");
    fuzz::require(
        result.spikelet_angle_deg > -90.0 - 1e-9 && result.spikelet_angle_deg <= 90.0 + 1e-9,
        "AS lies in (-90, 90]");
  }
  return 0;
}
