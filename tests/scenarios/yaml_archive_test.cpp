// The strict YAML archive on a config using every supported field type.
#include "scenarios/internal/yaml_archive.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace seatwin::scenarios::internal {
namespace {

struct Inner {
  double gain_db = -27.0;
  std::string pattern = "sinc2";
  template <class A>
  void Serialize(A* a) {
    a->Visit("gain_db", &gain_db, sim::Range{-100, 0});
    a->Visit("pattern", &pattern, sim::OneOf{{"sinc2", "gaussian"}});
  }
  bool operator==(const Inner&) const = default;
};

struct Everything {
  bool flag = false;
  int beam_count = 256;
  std::uint64_t seed = 1;
  double rate_hz = 10.0;
  std::string label = "x";
  Eigen::Vector3d p_m = Eigen::Vector3d(1, 2, 3);
  std::vector<double> list = {0.5};
  std::vector<Inner> inners;
  std::optional<Inner> maybe;
  std::optional<double> maybe_value;
  sim::PoseConfig X_BS;
  Inner inner;
  template <class A>
  void Serialize(A* a) {
    a->Visit("flag", &flag);
    a->Visit("beam_count", &beam_count, sim::Range{1, 4096});
    a->Visit("seed", &seed);
    a->Visit("rate_hz", &rate_hz, sim::Range{0.0, 1000.0});
    a->Visit("label", &label);
    a->Visit("p_m", &p_m);
    a->Visit("list", &list);
    a->Visit("inners", &inners);
    a->Visit("maybe", &maybe);
    a->Visit("maybe_value", &maybe_value);
    a->Visit("X_BS", &X_BS);
    a->Visit("inner", &inner);
  }
  bool operator==(const Everything&) const = default;
};

Everything Read(const std::string& yaml) {
  Everything e;
  YamlReadArchive a("t.yaml", ".");
  a.ReadRoot(ParseYaml(yaml, "t.yaml"), &e);
  return e;
}

std::string Write(Everything e) {
  YamlWriteArchive w;
  w.WriteRoot(e);
  return w.str();
}

std::string ErrorOf(const std::string& yaml) {
  try {
    Read(yaml);
  } catch (const sim::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(YamlArchive, ReadsEveryTypeAndKeepsDefaults) {
  const Everything e = Read(
      "flag: true\nbeam_count: 512\nrate_hz: 2.5\np_m: [4, 5, 6]\ninners: [{gain_db: -10}, {pattern: gaussian}]\n"
      "maybe: {gain_db: -3}\nX_BS: {translation_m: [0.1, 0, 0.2], rpy_deg: [0, 90, 0]}\n");
  EXPECT_TRUE(e.flag);
  EXPECT_EQ(e.beam_count, 512);
  EXPECT_EQ(e.rate_hz, 2.5);
  EXPECT_EQ(e.label, "x");  // default kept
  EXPECT_EQ(e.p_m, Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(e.inners.size(), 2u);
  EXPECT_EQ(e.inners[0].gain_db, -10.0);
  EXPECT_EQ(e.inners[1].pattern, "gaussian");
  ASSERT_TRUE(e.maybe.has_value());
  EXPECT_EQ(e.maybe->gain_db, -3.0);
  EXPECT_FALSE(e.maybe_value.has_value());
  EXPECT_EQ(e.X_BS.rpy_deg.y(), 90.0);
}

TEST(YamlArchive, WriteThenReadIsIdentity) {
  Everything e;
  e.flag = true;
  e.rate_hz = 0.1 + 0.2;  // not exactly representable in short decimal
  e.list = {1.0 / 3.0, -2.0, 1e-300};
  e.inners = {Inner{-1.5, "gaussian"}};
  e.maybe = Inner{};
  e.maybe_value = 7.0;
  e.label = "with: colon # and hash";
  const Everything back = Read(Write(e));
  EXPECT_EQ(back, e);
  EXPECT_EQ(Write(back), Write(e));  // canonical
}

TEST(YamlArchive, UnknownKeyIsLocated) {
  EXPECT_EQ(ErrorOf("flag: true\nbeam_cuont: 3\n"),
            "t.yaml:2:1: key 'beam_cuont': expected one of the known keys (X_BS, beam_count, flag, inner, inners, "
            "label, list, maybe, maybe_value, p_m, rate_hz, seed), found unknown key 'beam_cuont'");
  EXPECT_EQ(ErrorOf("inner:\n  gain_db: -1\n  colour: red\n"),
            "t.yaml:3:3: key 'inner.colour': expected one of the known keys (gain_db, pattern), found unknown key "
            "'colour'");
}

TEST(YamlArchive, WrongTypeIsLocated) {
  EXPECT_EQ(ErrorOf("beam_count: many\n"), "t.yaml:1:13: key 'beam_count': expected an integer, found 'many'");
  EXPECT_EQ(ErrorOf("beam_count: 2.5\n"), "t.yaml:1:13: key 'beam_count': expected an integer, found '2.5'");
  EXPECT_EQ(ErrorOf("flag: maybe\n"), "t.yaml:1:7: key 'flag': expected true or false, found 'maybe'");
  EXPECT_EQ(ErrorOf("p_m: [1, 2]\n"), "t.yaml:1:6: key 'p_m': expected a list of 3 numbers, found a list of 2 items");
  EXPECT_EQ(ErrorOf("inner: 3\n"), "t.yaml:1:8: key 'inner': expected a mapping, found '3'");
  EXPECT_EQ(ErrorOf("inners: [{gain_db: loud}]\n"),
            "t.yaml:1:20: key 'inners[0].gain_db': expected a number, found 'loud'");
  EXPECT_EQ(ErrorOf("seed: -4\n"), "t.yaml:1:7: key 'seed': expected a non-negative integer, found '-4'");
}

TEST(YamlArchive, OutOfRangeIsLocated) {
  EXPECT_EQ(ErrorOf("beam_count: 5000\n"),
            "t.yaml:1:13: key 'beam_count': expected a value in [1, 4096], found '5000'");
  EXPECT_EQ(ErrorOf("inner: {gain_db: 3}\n"),
            "t.yaml:1:18: key 'inner.gain_db': expected a value in [-100, 0], found '3'");
  EXPECT_EQ(ErrorOf("inner: {pattern: square}\n"),
            "t.yaml:1:18: key 'inner.pattern': expected one of {sinc2, gaussian}, found 'square'");
  EXPECT_EQ(ErrorOf("rate_hz: .nan\n"), "t.yaml:1:10: key 'rate_hz': expected a finite number, found '.nan'");
}

TEST(YamlArchive, SyntaxErrorSaysSyntaxError) {
  EXPECT_EQ(ErrorOf("flag: [true\n"), "t.yaml:2:1: syntax error: end of sequence flow not found");
}

struct WithFile {
  std::string mesh;
  template <class A>
  void Serialize(A* a) {
    a->Visit("mesh", &mesh, sim::FileRef{});
  }
};

TEST(YamlArchive, MissingReferencedFileIsLocated) {
  const auto dir = std::filesystem::temp_directory_path() / "seatwin_fileref";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "rock.glb") << "x";
  WithFile w;
  YamlReadArchive ok("s.yaml", dir);
  ok.ReadRoot(ParseYaml("mesh: rock.glb\n", "s.yaml"), &w);
  EXPECT_EQ(w.mesh, (dir / "rock.glb").string());
  YamlReadArchive bad("s.yaml", dir);
  try {
    bad.ReadRoot(ParseYaml("mesh: boulder.glb\n", "s.yaml"), &w);
    FAIL();
  } catch (const sim::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("s.yaml:1:7: key 'mesh': expected an existing file, found 'boulder.glb'", 0),
              0u)
        << e.what();
  }
}

// a run re-reads its own scenario.resolved.yaml from the run folder: a path relative to the scenario's folder
// must be written out absolute, or it no longer resolves there (a relative `description:` broke `seatwin run`)
TEST(YamlArchive, ReferencedFileBecomesAbsoluteWhenTheScenarioFolderIsRelative) {
  const auto dir = std::filesystem::temp_directory_path() / "seatwin_fileref_rel";
  std::filesystem::create_directories(dir / "scen");
  std::ofstream(dir / "scen" / "desc.yaml") << "x";
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);
  WithFile w;
  YamlReadArchive a("scen/s.yaml", "scen");
  a.ReadRoot(ParseYaml("mesh: desc.yaml\n", "scen/s.yaml"), &w);
  std::filesystem::current_path(cwd);
  EXPECT_TRUE(std::filesystem::path(w.mesh).is_absolute()) << w.mesh;
  EXPECT_EQ(w.mesh, (dir / "scen" / "desc.yaml").lexically_normal().string());
}

}  // namespace
}  // namespace seatwin::scenarios::internal
