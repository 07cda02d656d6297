#include <gtest/gtest.h>

#include "datethin/bunch/bunch.hpp"
#include "datethin/bunch/camera.hpp"

namespace db = datethin::bunch;

TEST(Determinism, SameSeedSameBytesDifferentSeedDifferentBytes) {
  for (const auto& set : db::table2_all()) {
    const auto a = db::serialize(db::generate_bunch(set.whorl, set.epoch, 1234));
    const auto b = db::serialize(db::generate_bunch(set.whorl, set.epoch, 1234));
    const auto c = db::serialize(db::generate_bunch(set.whorl, set.epoch, 1235));
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    EXPECT_GT(a.size(), 10000U);
  }
}

TEST(Determinism, EngineOverloadMatchesSeedOverload) {
  db::Engine engine(77);
  db::Bunch from_engine = db::generate_bunch(db::Whorl::third, db::Epoch::second, engine);
  from_engine.seed = 77;
  EXPECT_EQ(db::serialize(from_engine),
            db::serialize(db::generate_bunch(db::Whorl::third, db::Epoch::second, 77)));
}

TEST(Determinism, SameSeedSameImage) {
  const db::PinholeCamera camera = db::PinholeCamera{}.resized(320, 240);
  const db::Bunch bunch = db::generate_bunch(db::Whorl::second, db::Epoch::third, 8);
  const auto pose = db::default_bunch_pose(bunch, camera);
  db::RenderOptions options;
  options.clutter = true;
  options.clutter_seed = 1;
  db::BunchRenderer renderer;
  const cv::Mat a = renderer.render(bunch, pose, camera, options);
  const cv::Mat b = db::render_bunch(db::generate_bunch(db::Whorl::second, db::Epoch::third, 8),
                                     pose, camera, options);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}
