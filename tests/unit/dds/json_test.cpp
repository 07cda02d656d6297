#include "datethin/dds/json.hpp"
#include "datethin/dds/registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

using namespace datethin::dds;

TEST(Base64, RoundTripsAllLengths) {
  std::vector<std::uint8_t> bytes;
  for (int n = 0; n < 20; ++n) {
    const auto text = base64_encode(bytes);
    EXPECT_EQ(text.size() % 4, 0u);
    EXPECT_EQ(base64_decode(text), bytes);
    bytes.push_back(static_cast<std::uint8_t>(n * 37 + 1));
  }
  EXPECT_EQ(base64_encode(std::vector<std::uint8_t>{'M', 'a', 'n'}), "TWFu");
  EXPECT_THROW(base64_decode("abc"), JsonError);
  EXPECT_THROW(base64_decode("ab!d"), JsonError);
}

TEST(Json, TaskParametersRoundTrip) {
  Owned<datethin_TaskParameters> p;
  p->task_id = 17;
  p->revision = 3;
  p->kind = datethin_TASK_THINNING;
  p->whorl = datethin_WHORL_2;
  p->spikelet_angle_deg = -12.5;
  p->bundling_point_m = {0.1, 0.2, 1.9};
  set_string(p->camera_id, "cam-front");
  const auto j = to_json(*p);
  EXPECT_EQ(j["kind"], "TASK_THINNING");
  EXPECT_EQ(j["whorl"], "WHORL_2");
  EXPECT_EQ(j["camera_id"], "cam-front");
  EXPECT_DOUBLE_EQ(j["bundling_point_m"]["z"].get<double>(), 1.9);

  Owned<datethin_TaskParameters> back;
  from_json(j, *back);
  EXPECT_EQ(to_json(*back), j);
}

TEST(Json, TaskParametersCarryTheFirstFruitletAndPixelPoints) {
  const auto j = nlohmann::json::parse(R"({"first_fruitlet_distance_cm": 9.5,
      "bundling_point_px": {"u_px": 320.5, "v_px": 101},
      "box_corners_px": [{"u_px": 1, "v_px": 2}, {"u_px": 3, "v_px": 4}, {"u_px": 5, "v_px": 6}, {"u_px": 7, "v_px": 8}]})");
  Owned<datethin_TaskParameters> p;
  from_json(j, *p);
  EXPECT_DOUBLE_EQ(p->first_fruitlet_distance_cm, 9.5);
  EXPECT_DOUBLE_EQ(p->bundling_point_px.u_px, 320.5);
  EXPECT_DOUBLE_EQ(p->box_corners_px[3].v_px, 8.0);
  EXPECT_EQ(to_json(*p)["box_corners_px"], j["box_corners_px"]);
}

TEST(Json, ThreeBoxCornersAreRefusedByName) {
  Owned<datethin_TaskParameters> p;
  try {
    from_json(nlohmann::json::parse(R"({"box_corners_px": [{}, {}, {}]})"), *p);
    FAIL() << "accepted three corners";
  } catch (const JsonError& e) {
    EXPECT_EQ(std::string(e.what()), "field 'box_corners_px': expected an array of 4 elements");
  }
}

TEST(Json, MetaParametersCarryTheFixedLength) {
  Owned<datethin_MetaParameters> m;
  m->fixed_length_cm = 31.25;
  EXPECT_DOUBLE_EQ(to_json(*m)["fixed_length_cm"].get<double>(), 31.25);
}

TEST(Json, SequencesAndImageBytes) {
  Owned<datethin_CameraFrame> f;
  auto pixels = allocate(f->pixels, 5);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<std::uint8_t>(250 + i);
  f->width_px = 5;
  const auto j = to_json(*f);
  EXPECT_TRUE(j["pixels"].is_string());
  Owned<datethin_CameraFrame> back;
  from_json(j, *back);
  ASSERT_EQ(back->pixels._length, 5u);
  EXPECT_EQ(back->pixels._buffer[4], 254);

  Owned<datethin_Trajectory> t;
  auto wps = allocate(t->waypoints, 3);
  wps[2].t_s = 0.5;
  wps[2].tool_orientation.w = 1.0;
  const auto tj = to_json(*t);
  ASSERT_EQ(tj["waypoints"].size(), 3u);
  Owned<datethin_Trajectory> tback;
  from_json(tj, *tback);
  EXPECT_DOUBLE_EQ(tback->waypoints._buffer[2].t_s, 0.5);
}

TEST(Json, NonFiniteNumbersTravelAsStrings) {
  Owned<datethin_SonarReading> s;
  s->range_m = std::numeric_limits<double>::quiet_NaN();
  s->fruitlet_load_estimate = -std::numeric_limits<double>::infinity();
  const auto j = to_json(*s);
  EXPECT_EQ(j["range_m"], "NaN");
  EXPECT_EQ(j["fruitlet_load_estimate"], "-Infinity");
  Owned<datethin_SonarReading> back;
  from_json(j, *back);
  EXPECT_TRUE(std::isnan(back->range_m));
  EXPECT_EQ(find_non_finite(*back), std::optional<std::string>("range_m"));
}

TEST(Json, FindNonFiniteWalksNestedAndSequences) {
  Owned<datethin_Trajectory> t;
  EXPECT_FALSE(find_non_finite(*t).has_value());
  auto wps = allocate(t->waypoints, 4);
  wps[3].velocity_m_s.y = std::numeric_limits<double>::infinity();
  EXPECT_EQ(find_non_finite(*t), std::optional<std::string>("waypoints[3].velocity_m_s.y"));
}

TEST(Json, FindNonFiniteSeesEveryElementOfFixedArraysAndTheLastField) {
  // The quick pass that finds nothing must miss nothing the naming pass would name.
  for (int j = 0; j < 6; ++j) {
    datethin_ArmState s{};
    EXPECT_FALSE(find_non_finite(s).has_value());
    s.joint_velocity_rad_s[j] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(find_non_finite(s),
              std::optional<std::string>("joint_velocity_rad_s[" + std::to_string(j) + "]"));
  }
  datethin_ArmState s{};
  s.tracking_error_m = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(find_non_finite(s), std::optional<std::string>("tracking_error_m"));
}

TEST(Json, ErrorsNameTheField) {
  Owned<datethin_TaskParameters> p;
  auto message = [&](const nlohmann::json& j) {
    try {
      from_json(j, *p);
    } catch (const JsonError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message({{"revisoin", 1}}), testing::HasSubstr("'revisoin': unknown field"));
  EXPECT_THAT(message({{"kind", "TASK_JUGGLING"}}),
              testing::HasSubstr("unknown value 'TASK_JUGGLING'"));
  EXPECT_THAT(message({{"bundling_point_m", {{"x", "far"}}}}),
              testing::HasSubstr("'bundling_point_m.x': expected a number"));
  EXPECT_THAT(message({{"revision", -1}}), testing::HasSubstr("non-negative"));
  EXPECT_THAT(message({{"camera_id", std::string(40, 'c')}}), testing::HasSubstr("bound of 32"));
}

TEST(Registry, EveryTopicHasAnEntry) {
  const auto types = topic_types();
  EXPECT_EQ(types.size(), std::tuple_size_v<AllTopicTypes>);
  for (const auto& t : types) {
    EXPECT_EQ(find_topic_type(t.name), &t);
    EXPECT_STREQ(t.descriptor->m_typename,
                 (std::string("datethin::") + std::string(t.name)).c_str());
    // Zeroed sample -> JSON -> sample -> JSON is stable for every type.
    std::vector<unsigned char> a(t.sample_size, 0), b(t.sample_size, 0);
    const auto j = t.to_json(a.data());
    t.from_json(j, b.data());
    EXPECT_EQ(t.to_json(b.data()), j) << t.name;
    dds_sample_free(b.data(), t.descriptor, DDS_FREE_CONTENTS);
  }
  EXPECT_EQ(find_topic_type("NoSuchTopic"), nullptr);
}

namespace {
template <class T>
std::string from_json_error(const nlohmann::json& j) {
  Owned<T> sample;
  try {
    from_json(j, *sample);
  } catch (const JsonError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Json, SequencesLongerThanTheirIdlBoundAreRefusedByName) {
  // Accepted before, the sample then failed in Cyclone's serializer ("malformed bytes", no field).
  nlohmann::json counters = nlohmann::json::array();
  for (int i = 0; i < 33; ++i) counters.push_back(nlohmann::json::object());
  const auto m = from_json_error<datethin_ServiceStatus>({{"counters", counters}});
  EXPECT_THAT(m, testing::HasSubstr("field 'counters': 33 elements, more than its bound of 32"))
      << m;
  counters.erase(counters.begin());
  EXPECT_EQ(from_json_error<datethin_ServiceStatus>({{"counters", counters}}), "");
  // Nested: the path names the spikelet.
  nlohmann::json spikelet = {{"fruitlets", nlohmann::json::array()}};
  for (int i = 0; i < 257; ++i) spikelet["fruitlets"].push_back(nlohmann::json::object());
  const auto n =
      from_json_error<datethin_BunchTruth>({{"spikelets", {nlohmann::json::object(), spikelet}}});
  EXPECT_THAT(n, testing::HasSubstr(
                     "field 'spikelets[1].fruitlets': 257 elements, more than its bound of 256"))
      << n;
}

TEST(Json, NulInAStringIsRefused) {
  // "cam\u0000front" became "cam" silently.
  const auto m =
      from_json_error<datethin_TaskParameters>({{"camera_id", std::string("cam\0front", 9)}});
  EXPECT_THAT(m, testing::HasSubstr("field 'camera_id': string contains a NUL character")) << m;
}

TEST(Json, DeeplyNestedValuesGiveShortMessages) {
  nlohmann::json deep = nlohmann::json::array();
  for (int i = 0; i < 10000; ++i) {
    nlohmann::json outer = nlohmann::json::array();
    outer.push_back(std::move(deep));
    deep = std::move(outer);
  }
  // Moved in, not copied: copying a 10,000-deep value recurses once per level (it overflowed the
  // stack of the unoptimised ASan build).
  nlohmann::json sample = nlohmann::json::object();
  sample["revision"] = std::move(deep);
  const auto m = from_json_error<datethin_TaskParameters>(sample);
  EXPECT_THAT(
      m, testing::HasSubstr("field 'revision': expected an integer, got an array of 1 elements"))
      << m;
}
