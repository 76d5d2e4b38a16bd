// The world section: kinds, validation errors, placement by X_WO, built-in worlds, and that Serialize
// visits every key (with a recording archive standing in for the YAML loader).
#include "scenes/world_config.h"

#include <gtest/gtest.h>

#include <set>
#include <type_traits>

#include "scenes/scene_utils.h"
#include "sim/error.h"

namespace seatwin::scenes {
namespace {

// an archive that records the key paths it is shown, recursing into nested configs
struct KeyRecorder {
  std::string prefix;
  std::set<std::string>* keys;
  template <class T>
  static constexpr bool kNested = requires(T t, KeyRecorder* a) {
    t.Serialize(a);
  };
  template <class T, class... Bounds>
  void Visit(const char* name, T* value, Bounds...) {
    keys->insert(prefix + name);
    using V = std::remove_cv_t<T>;
    if constexpr (kNested<V>) {
      KeyRecorder sub{prefix + name + ".", keys};
      value->Serialize(&sub);
    } else if constexpr (requires { typename V::value_type; } && !std::is_same_v<V, std::string>) {
      using E = typename V::value_type;
      if constexpr (kNested<E>) {
        E e{};
        KeyRecorder sub{prefix + name + ".", keys};
        e.Serialize(&sub);
      }
    }
  }
};

TEST(WorldConfigTest, SerializeVisitsEveryKey) {
  WorldConfig w;
  std::set<std::string> keys;
  KeyRecorder rec{"", &keys};
  w.Serialize(&rec);
  EXPECT_TRUE(keys.count("objects"));
  EXPECT_TRUE(keys.count("objects.seabed.pockmarks.diameter_m"));
  EXPECT_TRUE(keys.count("objects.X_WO.rpy_deg"));
  EXPECT_TRUE(keys.count("objects.tank.X_O_prism.translation_m"));
  EXPECT_TRUE(keys.count("objects.harbour.breakwater_side_slope_deg"));
  EXPECT_TRUE(keys.count("objects.pipes.segments"));
  EXPECT_TRUE(keys.count("objects.gltf"));
}

TEST(WorldConfigTest, KindFromTheSectionPresent) {
  WorldObjectConfig o;
  o.name = "a";
  EXPECT_THROW((void)o.Kind(), sim::InputError);
  o.generator = "tank";
  EXPECT_EQ(o.Kind(), "tank");
  o.generator.reset();
  o.pipes = PipesConfig{};
  EXPECT_EQ(o.Kind(), "pipes");
  o.generator = "seabed";
  EXPECT_THROW((void)o.Kind(), sim::InputError);
  o.generator.reset();
  o.tank = TankConfig{};
  EXPECT_THROW((void)o.Kind(), sim::InputError);
}

TEST(WorldConfigTest, DuplicateNamesAreRejected) {
  WorldConfig w = BuiltinWorld("tank");
  w.objects.push_back(w.objects[0]);
  try {
    w.Validate();
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate 'tank'"), std::string::npos) << e.what();
  }
}

TEST(WorldConfigTest, ObjectsArePlacedByXWOAndPrefixed) {
  WorldConfig w = BuiltinWorld("pipes");
  const Scene at_10 = BuildWorld(w, 1, "", nullptr);
  w.objects[0].X_WO.translation_m = {5.0, -3.0, 20.0};
  w.objects[0].X_WO.rpy_deg = {0.0, 0.0, 90.0};
  const Scene moved = BuildWorld(w, 1, "", nullptr);
  ASSERT_EQ(at_10.objects.size(), moved.objects.size());
  EXPECT_EQ(moved.objects[0].name, "pipes/pipes");
  const Aabb a = Bounds(at_10), b = Bounds(moved);
  // yaw 90°: x extent ↔ y extent; the floor plate top (z = 0 in O) at z = 20
  EXPECT_NEAR(a.max.x() - a.min.x(), b.max.y() - b.min.y(), 1e-4);
  EXPECT_NEAR(b.max.z(), 20.0 + 0.1, 1e-4);
  EXPECT_NEAR(0.5 * (b.min.x() + b.max.x()), 5.0, 1e-4);
}

class BuiltinWorldTest : public ::testing::TestWithParam<std::string> {};

TEST_P(BuiltinWorldTest, Builds) {
  const Scene s = BuildWorld(BuiltinWorld(GetParam()), 42, "", nullptr);
  EXPECT_GT(TriangleCount(s), 100u);
  for (const auto& o : s.objects)
    EXPECT_EQ(o.name.rfind(GetParam() == "seabed_1km2" ? "seabed/" : GetParam() + "/", 0), 0u);
}

// seabed_1km2 (32 M triangles) is exercised by `seatwin bench rays`, not by unit tests
INSTANTIATE_TEST_SUITE_P(Names, BuiltinWorldTest, ::testing::Values("seabed", "pockmarks", "harbour", "pipes", "tank"));

TEST(WorldConfigTest, UnknownBuiltinIsAnInputError) {
  EXPECT_THROW((void)BuiltinWorld("atlantis"), sim::InputError);
  EXPECT_EQ(BuiltinWorldNames().size(), 6u);
}

TEST(WorldConfigTest, TheBenchmarkSeabedIsOneSquareKilometreAtQuarterMetre) {
  const WorldConfig w = BuiltinWorld("seabed_1km2");
  ASSERT_TRUE(w.objects[0].seabed.has_value());
  EXPECT_EQ(w.objects[0].seabed->extent_m, Eigen::Vector2d(1000.0, 1000.0));
  EXPECT_EQ(w.objects[0].seabed->resolution_m, 0.25);
}

}  // namespace
}  // namespace seatwin::scenes
