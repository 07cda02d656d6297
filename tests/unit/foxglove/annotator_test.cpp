#include "datethin/foxglove/annotator.hpp"

#include <gtest/gtest.h>

namespace fg = datethin::foxglove;

namespace {

// A camera at the origin looking along +z: a point (x, y, z) lands at (cx + f x / z, cy + f y / z).
fg::CameraView camera() {
  return {.position_m = Eigen::Vector3d::Zero(),
          .orientation = Eigen::Quaterniond::Identity(),
          .fx_px = 500,
          .fy_px = 500,
          .cx_px = 320,
          .cy_px = 240};
}

const std::array<fg::PixelPoint, 4> kBox{{{10, 20}, {30, 20}, {30, 60}, {10, 60}}};

}  // namespace

TEST(Projection, APointInFrontLandsOnThePinholeImage) {
  const auto p = fg::project({0.1, -0.2, 2.0}, camera());
  ASSERT_TRUE(p.has_value());
  EXPECT_DOUBLE_EQ(p->x_px, 345.0);
  EXPECT_DOUBLE_EQ(p->y_px, 190.0);
}

TEST(Projection, APointBehindTheCameraHasNoImage) {
  EXPECT_FALSE(fg::project({0.0, 0.0, -1.0}, camera()).has_value());
}

class AnnotatorTest : public testing::Test {
 protected:
  fg::Annotator annotator_;
};

TEST_F(AnnotatorTest, ATaskWhoseFrameWasNotSeenHasNoAnnotations) {
  EXPECT_FALSE(annotator_.on_task(1, "cam", 7, 100, kBox, {20, 20}).has_value());
}

TEST_F(AnnotatorTest, ATaskIsDrawnOnItsFrameWithTheBoxAndTheBundlingPoint) {
  annotator_.on_frame("cam", 7, camera());
  const auto a = annotator_.on_task(1, "cam", 7, 100, kBox, {20, 20});
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->camera_id, "cam");
  EXPECT_EQ(a->annotations.time_ns, 100);
  ASSERT_EQ(a->annotations.box.size(), 4u);
  EXPECT_DOUBLE_EQ(a->annotations.box[2].y_px, 60.0);
  ASSERT_TRUE(a->annotations.bundling_point.has_value());
  EXPECT_FALSE(a->annotations.cut_point.has_value());
}

TEST_F(AnnotatorTest, TheCutIsProjectedThroughTheTasksFrame) {
  annotator_.on_frame("cam", 7, camera());
  (void)annotator_.on_task(1, "cam", 7, 100, kBox, {20, 20});
  const auto a = annotator_.on_cut(1, {0.0, 0.2, 2.0});
  ASSERT_TRUE(a.has_value());
  ASSERT_TRUE(a->annotations.cut_point.has_value());
  EXPECT_DOUBLE_EQ(a->annotations.cut_point->x_px, 320.0);
  EXPECT_DOUBLE_EQ(a->annotations.cut_point->y_px, 290.0);
  EXPECT_EQ(a->annotations.box.size(), 4u) << "the box stays";
}

TEST_F(AnnotatorTest, ACutOfAnUnknownTaskHasNoAnnotations) {
  EXPECT_FALSE(annotator_.on_cut(9, {0.0, 0.0, 1.0}).has_value());
}
