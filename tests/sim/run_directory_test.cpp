// The output rule of sim/run_directory.h: never delete what seatwin did not create.
#include "sim/run_directory.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sim/dataset.h"
#include "sim/error.h"

namespace seatwin::sim {
namespace {

namespace fs = std::filesystem;

// a fresh empty folder for one test
fs::path Fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("seatwin_rundir_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

void Put(const fs::path& p, const std::string& content) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << content;
}

// a committed seatwin run at `dir` holding `file`
void MakeSeatwinRun(const fs::path& dir, const std::string& file) {
  RunDirectory run(dir);
  run.WriteText(file, "old run\n");
  Manifest m;
  m.seatwin_version = "0.test";
  m.complete = true;
  run.WriteText("manifest.json", ManifestToJson(m));
  run.Commit();
}

// the InputError message of constructing a RunDirectory, or "" when it was accepted (and committed)
std::string Refusal(const fs::path& target, const OutputPolicy& policy = {}) {
  try {
    RunDirectory run(target, policy);
    run.WriteText("new.txt", "new\n");
    run.Commit();
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(RunDirectory, NonEmptyUserFolderIsRefusedAndItsFileSurvives) {
  const fs::path dir = Fresh("user_folder");
  Put(dir / "out/thesis.tex", "precious\n");
  for (bool overwrite : {false, true}) {
    OutputPolicy policy;
    policy.overwrite = overwrite;
    const std::string why = Refusal(dir / "out", policy);
    EXPECT_NE(why.find(overwrite ? "not a seatwin run directory" : "not empty"), std::string::npos) << why;
    EXPECT_EQ(Slurp(dir / "out/thesis.tex"), "precious\n");
    EXPECT_FALSE(fs::exists(dir / "out/new.txt"));
    EXPECT_FALSE(fs::exists(dir / "out.partial"));  // refused before anything was created
  }
  // a manifest.json that is not seatwin's does not make a run directory
  Put(dir / "out/manifest.json", "{\"name\": \"my project\"}\n");
  EXPECT_FALSE(IsSeatwinRunDirectory(dir / "out"));
  OutputPolicy overwrite;
  overwrite.overwrite = true;
  EXPECT_NE(Refusal(dir / "out", overwrite), "");
  EXPECT_EQ(Slurp(dir / "out/thesis.tex"), "precious\n");
  fs::remove_all(dir);
}

TEST(RunDirectory, RegularFileOrDanglingSymlinkIsRefused) {
  const fs::path dir = Fresh("regular_file");
  Put(dir / "notes.txt", "keep me\n");
  fs::create_symlink(dir / "nowhere", dir / "dangling");
  OutputPolicy overwrite;
  overwrite.overwrite = true;
  for (const char* name : {"notes.txt", "dangling"})
    for (const OutputPolicy& policy : {OutputPolicy{}, overwrite})
      EXPECT_NE(Refusal(dir / name, policy).find("not a folder"), std::string::npos) << name;
  EXPECT_EQ(Slurp(dir / "notes.txt"), "keep me\n");
  EXPECT_TRUE(fs::is_symlink(dir / "dangling"));
  fs::remove_all(dir);
}

TEST(RunDirectory, InputItsAncestorsAndDescendantsAreRefusedEvenWithOverwrite) {
  const fs::path dir = Fresh("inputs");
  MakeSeatwinRun(dir / "run", "sensors/dvl/dvl.csv");  // a replaceable run that is also the input
  const std::string before = Slurp(dir / "run/sensors/dvl/dvl.csv");
  OutputPolicy policy;
  policy.overwrite = true;
  policy.inputs = {dir / "run"};
  for (const fs::path& target : {dir / "run", fs::path(dir.string() + "/run/"), dir / "run/../run/.", dir / "run/est"})
    EXPECT_NE(Refusal(target, policy).find("input"), std::string::npos) << target;
  // an ancestor of the input (itself a seatwin run holding the scenario file that is read)
  policy.inputs = {dir / "run/scenario.yaml"};
  EXPECT_NE(Refusal(dir / "run", policy).find("holds the input"), std::string::npos);
  // the partial folder may not be the input either (`slam X.partial --out X`)
  policy.inputs = {dir / "x.partial"};
  EXPECT_NE(Refusal(dir / "x", policy).find("input"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "x"));
  EXPECT_EQ(Slurp(dir / "run/sensors/dvl/dvl.csv"), before);
  EXPECT_TRUE(IsSeatwinRunDirectory(dir / "run"));
  fs::remove_all(dir);
}

TEST(RunDirectory, DotInAFolderWithFilesIsRefused) {
  const fs::path dir = Fresh("dot");
  Put(dir / "data.csv", "1,2\n");
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  const std::string plain = Refusal(".");
  OutputPolicy as_input;
  as_input.overwrite = true;
  as_input.inputs = {"data.csv"};
  const std::string input = Refusal(".", as_input);
  fs::current_path(cwd);
  EXPECT_NE(plain.find("not empty"), std::string::npos) << plain;
  EXPECT_NE(input.find("holds the input"), std::string::npos) << input;
  EXPECT_EQ(Slurp(dir / "data.csv"), "1,2\n");
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  fs::remove_all(dir);
}

TEST(RunDirectory, TrailingSlashCommitsToTheRightPlace) {
  const fs::path dir = Fresh("slash");
  {
    RunDirectory run(dir.string() + "/out/");
    EXPECT_EQ(run.partial_dir(), NormalisedPath(dir) / "out.partial");
    run.WriteText("est/dr.tum", "0 0 0 0 0 0 0 1\n");
    run.Commit();
    EXPECT_EQ(run.final_dir(), NormalisedPath(dir) / "out");
  }
  EXPECT_EQ(Slurp(dir / "out/est/dr.tum"), "0 0 0 0 0 0 0 1\n");
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  EXPECT_FALSE(fs::exists(dir / "out" / RunDirectory::kPartialMarker));
  // an empty folder is taken (also through '.' and '..' in the path)
  fs::create_directories(dir / "empty");
  EXPECT_EQ(Refusal(dir / "out/../empty/."), "");
  EXPECT_EQ(Slurp(dir / "empty/new.txt"), "new\n");
  fs::remove_all(dir);
}

TEST(RunDirectory, StalePartialIsDeletedOnlyWhenSeatwinMadeIt) {
  const fs::path dir = Fresh("stale");
  Put(dir / "out.partial/mine.txt", "not seatwin's\n");
  EXPECT_NE(Refusal(dir / "out").find("not made by seatwin"), std::string::npos);
  EXPECT_EQ(Slurp(dir / "out.partial/mine.txt"), "not seatwin's\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  // one seatwin left (a kill -9: the marker is there) is replaced
  Put(dir / "b.partial/sensors/dvl/dvl.csv", "half\n");
  Put(dir / "b.partial" / RunDirectory::kPartialMarker, "seatwin\n");
  EXPECT_EQ(Refusal(dir / "b"), "");
  EXPECT_FALSE(fs::exists(dir / "b/sensors"));
  EXPECT_TRUE(fs::exists(dir / "b/new.txt"));
  // one killed between creating the folder and renaming its marker into place (empty, or only the
  // marker's temporary; seen in the kill -9 fault test) is replaced too, and a marker temporary beside a
  // user's file is not enough
  fs::create_directories(dir / "c.partial");
  EXPECT_EQ(Refusal(dir / "c"), "");
  Put(dir / "d.partial" / (std::string(RunDirectory::kPartialMarker) + ".tmp"), "seat");
  EXPECT_EQ(Refusal(dir / "d"), "");
  Put(dir / "e.partial" / (std::string(RunDirectory::kPartialMarker) + ".tmp"), "seat");
  Put(dir / "e.partial/mine.txt", "not seatwin's\n");
  EXPECT_NE(Refusal(dir / "e").find("not made by seatwin"), std::string::npos);
  EXPECT_EQ(Slurp(dir / "e.partial/mine.txt"), "not seatwin's\n");
  fs::remove_all(dir);
}

TEST(RunDirectory, UncommittedRunRemovesItsOwnPartial) {
  const fs::path dir = Fresh("uncommitted");
  try {
    RunDirectory run(dir / "out");
    run.WriteText("scenario.resolved.yaml", "x\n");
    EXPECT_TRUE(fs::exists(dir / "out.partial/scenario.resolved.yaml"));
    throw InputError(FileLocation{"world"}, "an error while building the world");
  } catch (const InputError&) {
  }
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  RunDirectory run(dir / "out");
  run.Abandon();
  EXPECT_FALSE(fs::exists(dir / "out.partial"));
  EXPECT_THROW(run.Commit(), InputError);
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(RunDirectory, OverwriteReplacesOnlyASeatwinRun) {
  const fs::path dir = Fresh("overwrite");
  MakeSeatwinRun(dir / "run", "old.txt");
  EXPECT_NE(Refusal(dir / "run").find("--overwrite"), std::string::npos);  // not without asking
  EXPECT_TRUE(fs::exists(dir / "run/old.txt"));
  OutputPolicy overwrite;
  overwrite.overwrite = true;
  {
    // a run that fails leaves the previous one intact
    RunDirectory failed(dir / "run", overwrite);
    failed.WriteText("half.txt", "x\n");
  }
  EXPECT_TRUE(fs::exists(dir / "run/old.txt"));
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  EXPECT_EQ(Refusal(dir / "run", overwrite), "");
  EXPECT_FALSE(fs::exists(dir / "run/old.txt"));
  EXPECT_EQ(Slurp(dir / "run/new.txt"), "new\n");
  EXPECT_FALSE(fs::exists(dir / "run.old"));
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  fs::remove_all(dir);
}

TEST(RunDirectory, TargetThatAppearsDuringTheRunIsNotReplaced) {
  const fs::path dir = Fresh("appears");
  RunDirectory run(dir / "out");
  run.WriteText("metrics.json", "{}\n");
  Put(dir / "out/user.txt", "made meanwhile\n");
  EXPECT_THROW(run.Commit(), InputError);
  EXPECT_EQ(Slurp(dir / "out/user.txt"), "made meanwhile\n");
  // the finished run is kept for the user, unmarked (no later run deletes it)
  EXPECT_EQ(Slurp(dir / "out.partial/metrics.json"), "{}\n");
  EXPECT_FALSE(fs::exists(dir / "out.partial" / RunDirectory::kPartialMarker));
  fs::remove_all(dir);
}

TEST(RunDirectory, SymlinksAreResolvedBeforeTheChecks) {
  const fs::path dir = Fresh("symlink");
  Put(dir / "real/keep.txt", "kept\n");
  fs::create_symlink(dir / "real", dir / "link");
  EXPECT_NE(Refusal(dir / "link").find("not empty"), std::string::npos);
  // an empty folder, but inside the input named through the link
  OutputPolicy policy;
  policy.inputs = {dir / "link"};
  fs::create_directories(dir / "real/sub");
  EXPECT_NE(Refusal(dir / "real/sub", policy).find("lies inside the input"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "real/sub/new.txt"));
  EXPECT_EQ(NormalisedPath(dir / "link/"), NormalisedPath(dir / "real"));
  EXPECT_EQ(Slurp(dir / "real/keep.txt"), "kept\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace seatwin::sim
