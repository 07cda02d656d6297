// The field lists of fields.hpp against idl/datethin.idl itself: a member added to an IDL struct
// but not to its field list would vanish silently from echo, pub, export and the sample checks.
// The IDL is read as text (its path comes from CMake), so the test needs no generated metadata.
#include "datethin/dds/fields.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

using namespace datethin;

namespace {

// The IDL without comments.
std::string idl_text() {
  std::ifstream in(DATETHIN_IDL_PATH);
  EXPECT_TRUE(in) << "cannot read " << DATETHIN_IDL_PATH;
  std::stringstream all;
  all << in.rdbuf();
  return std::regex_replace(all.str(), std::regex("//[^\n]*"), "");
}

// Member names per struct, in IDL order: the identifier before each `;` (after `[N]` is cut).
std::map<std::string, std::vector<std::string>> idl_struct_members() {
  std::map<std::string, std::vector<std::string>> out;
  const std::string text = idl_text();
  const std::regex struct_re(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member_re(R"((\w+)\s*(\[[^\]]*\])?\s*;)");
  for (std::sregex_iterator s(text.begin(), text.end(), struct_re), end; s != end; ++s) {
    auto& members = out[(*s)[1].str()];
    const std::string body = (*s)[2].str();
    for (std::sregex_iterator m(body.begin(), body.end(), member_re); m != end; ++m)
      members.push_back((*m)[1].str());
  }
  return out;
}

std::map<std::string, std::vector<std::string>> idl_enum_values() {
  std::map<std::string, std::vector<std::string>> out;
  const std::string text = idl_text();
  const std::regex enum_re(R"(enum\s+(\w+)\s*\{([^}]*)\})");
  const std::regex value_re(R"(\w+)");
  for (std::sregex_iterator e(text.begin(), text.end(), enum_re), end; e != end; ++e) {
    auto& values = out[(*e)[1].str()];
    const std::string body = (*e)[2].str();
    for (std::sregex_iterator v(body.begin(), body.end(), value_re); v != end; ++v)
      values.push_back(v->str());
  }
  return out;
}

struct NameCollector {
  std::vector<std::string> names;
  template <class F>
  void operator()(const char* name, const F&) {
    names.emplace_back(name);
  }
};

// Every struct of the IDL, by its IDL name. A struct missing here fails StructsAreAllListed.
#define DATETHIN_STRUCT(Type)                \
  std::pair<const char*, datethin_##Type*> { \
#Type, nullptr                           \
  }
const auto kStructs = std::make_tuple(
    DATETHIN_STRUCT(Header), DATETHIN_STRUCT(Vector3), DATETHIN_STRUCT(Quaternion),
    DATETHIN_STRUCT(Pose), DATETHIN_STRUCT(PixelPoint), DATETHIN_STRUCT(CameraIntrinsics),
    DATETHIN_STRUCT(CaptureContext), DATETHIN_STRUCT(CameraFrame), DATETHIN_STRUCT(SonarReading),
    DATETHIN_STRUCT(Fruitlet), DATETHIN_STRUCT(Spikelet), DATETHIN_STRUCT(BunchSway),
    DATETHIN_STRUCT(BunchTruth), DATETHIN_STRUCT(TaskParameters), DATETHIN_STRUCT(ThrowRequest),
    DATETHIN_STRUCT(MetaParameters), DATETHIN_STRUCT(Waypoint), DATETHIN_STRUCT(DmpParameters),
    DATETHIN_STRUCT(Trajectory), DATETHIN_STRUCT(TaskOutcome), DATETHIN_STRUCT(TaskCancel),
    DATETHIN_STRUCT(ArmState), DATETHIN_STRUCT(SafetyStop), DATETHIN_STRUCT(Counter),
    DATETHIN_STRUCT(ServiceStatus), DATETHIN_STRUCT(SimClock));
#undef DATETHIN_STRUCT

// Field-list names per struct, as fields.hpp gives them.
std::map<std::string, std::vector<std::string>> field_list_members() {
  std::map<std::string, std::vector<std::string>> out;
  std::apply(
      [&](const auto&... entry) {
        (
            [&] {
              using T = std::remove_pointer_t<decltype(entry.second)>;
              const T sample{};
              NameCollector c;
              dds::visit_fields(c, sample);
              out[entry.first] = c.names;
            }(),
            ...);
      },
      kStructs);
  return out;
}

#define DATETHIN_ENUM_VALUES(Type)                                                     \
  {                                                                                    \
#Type, std::vector < std::string>(dds::EnumNames <datethin_##Type>::names.begin(), \
                                      dds::EnumNames <datethin_##Type>::names.end())   \
  }

}  // namespace

TEST(FieldsCoverIdl, TheIdlIsRead) {
  const auto idl = idl_struct_members();
  ASSERT_TRUE(idl.contains("TaskParameters"));
  EXPECT_THAT(idl.at("TaskParameters"), ::testing::Contains("first_fruitlet_distance_cm"));
  EXPECT_THAT(idl.at("TaskParameters"), ::testing::Contains("box_corners_px"));
}

TEST(FieldsCoverIdl, StructsAreAllListed) {
  const auto lists = field_list_members();
  for (const auto& [name, members] : idl_struct_members()) {
    EXPECT_TRUE(lists.contains(name))
        << "IDL struct " << name << " is not checked here (kStructs) ";
  }
}

TEST(FieldsCoverIdl, EveryStructsFieldListHoldsItsIdlMembersInOrder) {
  const auto idl = idl_struct_members();
  for (const auto& [name, listed] : field_list_members()) {
    SCOPED_TRACE("struct " + name + " (fields.hpp against idl/datethin.idl)");
    ASSERT_TRUE(idl.contains(name)) << "not in the IDL";
    EXPECT_EQ(listed, idl.at(name));
  }
}

TEST(FieldsCoverIdl, EveryEnumsNamesAreItsIdlValuesInOrder) {
  const std::map<std::string, std::vector<std::string>> listed{
      DATETHIN_ENUM_VALUES(TaskKind),      DATETHIN_ENUM_VALUES(Whorl),
      DATETHIN_ENUM_VALUES(Epoch),         DATETHIN_ENUM_VALUES(Stage),
      DATETHIN_ENUM_VALUES(TaskStatus),    DATETHIN_ENUM_VALUES(ImageEncoding),
      DATETHIN_ENUM_VALUES(FlightModel),   DATETHIN_ENUM_VALUES(ArmMode),
      DATETHIN_ENUM_VALUES(SafetyCommand), DATETHIN_ENUM_VALUES(ServiceState)};
  EXPECT_EQ(listed, idl_enum_values());
}
