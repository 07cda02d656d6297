#include "datethin/foxglove/images.hpp"
#include "datethin/runtime/base64.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

namespace fg = datethin::foxglove;
using nlohmann::json;

namespace {
const std::vector<std::uint8_t> kPixels{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};

fg::Image image(const char* encoding, std::uint32_t width, std::uint32_t height) {
  return {.time_ns = 1'798'171'733'693'569'304,
          .frame_id = "cam-1",
          .encoding = encoding,
          .width_px = width,
          .height_px = height,
          .data = kPixels};
}
}  // namespace

TEST(FoxgloveTime, SplitsNanosecondsIntoSecondsAndNanoseconds) {
  EXPECT_EQ(fg::timestamp(1'798'171'733'693'569'304),
            (json{{"sec", 1'798'171'733}, {"nsec", 693'569'304}}));
  EXPECT_EQ(fg::timestamp(-5), (json{{"sec", 0}, {"nsec", 0}}));
}

TEST(FoxgloveImage, ARawFrameIsARawImageWithItsStep) {
  const json m = fg::image_message(image("bgr8", 2, 2));
  EXPECT_EQ(m["width"], 2);
  EXPECT_EQ(m["height"], 2);
  EXPECT_EQ(m["encoding"], "bgr8");
  EXPECT_EQ(m["step"], 6);
  EXPECT_EQ(m["frame_id"], "cam-1");
  EXPECT_EQ(datethin::runtime::base64_decode(m["data"].get<std::string>()), kPixels);
  EXPECT_FALSE(m.contains("format"));
  EXPECT_EQ(fg::image_message(image("mono8", 4, 3))["step"], 4);
}

TEST(FoxgloveImage, APngOrJpegFrameIsACompressedImageWithItsFormat) {
  for (const char* format : {"png", "jpeg"}) {
    const json m = fg::image_message(image(format, 0, 0));
    EXPECT_EQ(m["format"], format);
    EXPECT_FALSE(m.contains("width")) << format;
    EXPECT_EQ(datethin::runtime::base64_decode(m["data"].get<std::string>()), kPixels);
  }
}

TEST(FoxgloveImage, EveryMessageHoldsEveryPropertyItsSchemaNames) {
  const auto properties = [](const fg::Schema& s) {
    const json schema = json::parse(s.text);  // alive while its items are iterated
    std::vector<std::string> names;
    for (const auto& [name, _] : schema["properties"].items()) names.push_back(name);
    return names;
  };
  const json raw = fg::image_message(image("bgr8", 2, 2));
  for (const std::string& p : properties(fg::raw_image_schema())) EXPECT_TRUE(raw.contains(p)) << p;
  const json png = fg::image_message(image("png", 0, 0));
  for (const std::string& p : properties(fg::compressed_image_schema()))
    EXPECT_TRUE(png.contains(p)) << p;
  const json a =
      fg::annotations_message({.time_ns = 1, .box = {}, .bundling_point = {}, .cut_point = {}});
  for (const std::string& p : properties(fg::image_annotations_schema()))
    EXPECT_TRUE(a.contains(p)) << p;
  EXPECT_EQ(fg::raw_image_schema().encoding, "jsonschema");
  EXPECT_EQ(fg::raw_image_schema().name, "foxglove.RawImage");
}

TEST(FoxgloveAnnotations, TheBoxIsALineLoopAndThePointsAreLabelledCircles) {
  fg::Annotations a;
  a.time_ns = 2'000'000'001;
  a.box = {{0, 0}, {10, 0}, {10, 5}, {0, 5}};
  a.bundling_point = fg::PixelPoint{5, 1};
  a.cut_point = fg::PixelPoint{5, 4};
  const json m = fg::annotations_message(a);
  ASSERT_EQ(m["points"].size(), 1U);
  EXPECT_EQ(m["points"][0]["type"], 2) << "LINE_LOOP";
  EXPECT_EQ(m["points"][0]["points"].size(), 4U);
  EXPECT_EQ(m["points"][0]["points"][2], (json{{"x", 10.0}, {"y", 5.0}}));
  ASSERT_EQ(m["circles"].size(), 2U);
  EXPECT_EQ(m["circles"][1]["position"], (json{{"x", 5.0}, {"y", 4.0}}));
  EXPECT_EQ(m["circles"][0]["timestamp"], (json{{"sec", 2}, {"nsec", 1}}));
  ASSERT_EQ(m["texts"].size(), 2U);
  EXPECT_EQ(m["texts"][1]["text"], "cut");
}

TEST(FoxgloveAnnotations, WithoutACutPointOnlyTheBoxAndTheBundlingPoint) {
  fg::Annotations a;
  a.box = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  a.bundling_point = fg::PixelPoint{0.5, 0.5};
  const json m = fg::annotations_message(a);
  EXPECT_EQ(m["circles"].size(), 1U);
  EXPECT_EQ(m["texts"][0]["text"], "bundling point");
}
