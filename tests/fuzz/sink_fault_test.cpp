// The write faults a FileSink injects (sim/byte_sink.h, SEATWIN_FAULT_INJECT; issue 25, docs/reliability.md):
// which file a spec names, and that each fault fails the sink as the real error does (an InputError naming the
// file and ENOSPC, nothing left at the path or its temporary), and a file the fault spares is written whole.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/byte_sink.h"
#include "sim/error.h"

namespace seatwin::sim {
namespace {

namespace fs = std::filesystem;
using Kind = SinkFault::Kind;

// a deterministic byte pattern of n bytes
std::string Pattern(std::size_t n) {
  std::string s(n, '\0');
  std::uint32_t x = 977;
  for (auto& c : s) {
    x = x * 1664525u + 1013904223u;
    c = static_cast<char>(x >> 24);
  }
  return s;
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("seatwin_sink_fault_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// SEATWIN_FAULT_INJECT set for one scope (the tests of this process run one at a time)
struct ScopedFault {
  explicit ScopedFault(const std::string& spec) { ::setenv("SEATWIN_FAULT_INJECT", spec.c_str(), 1); }
  ~ScopedFault() { ::unsetenv("SEATWIN_FAULT_INJECT"); }
};

// writes `bytes` through a FileSink in pieces of 1000 bytes; returns the error message ("" if none)
std::string WriteThrough(const fs::path& p, const std::string& bytes) {
  try {
    FileSink out(p);
    for (std::size_t at = 0; at < bytes.size(); at += 1000)
      out.Write(bytes.data() + at, std::min<std::size_t>(1000, bytes.size() - at));
    out.Close();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SinkFault, SpecNamesAFileByWholeComponentsOfTheEndOfItsPath) {
  const fs::path p = "/runs/a/sensors/mbes/pings.bin";
  EXPECT_EQ(SinkFaultFor("pings.bin:close", p).kind, Kind::kClose);
  EXPECT_EQ(SinkFaultFor("mbes/pings.bin:close", p).kind, Kind::kClose);
  EXPECT_EQ(SinkFaultFor("/runs/a/sensors/mbes/pings.bin:close", p).kind, Kind::kClose);
  EXPECT_EQ(SinkFaultFor("*:close", p).kind, Kind::kClose);
  EXPECT_EQ(SinkFaultFor("ings.bin:close", p).kind, Kind::kNone);  // (not a whole component)
  EXPECT_EQ(SinkFaultFor("pings.ply:close", p).kind, Kind::kNone);
  EXPECT_EQ(SinkFaultFor("", p).kind, Kind::kNone);
  const SinkFault after = SinkFaultFor("pings.bin:after=4097", p);
  EXPECT_EQ(after.kind, Kind::kAfterBytes);
  EXPECT_EQ(after.n, 4097u);
  const SinkFault flush = SinkFaultFor("pings.bin:flush=2", p);
  EXPECT_EQ(flush.kind, Kind::kFlush);
  EXPECT_EQ(flush.n, 2u);
}

TEST(SinkFault, MalformedSpecIsAnInputErrorNamingTheVariable) {
  for (const char* bad : {"close", ":close", "a.bin:", "a.bin:after=", "a.bin:after=-1", "a.bin:after=1x",
                          "a.bin:flush=0", "a.bin:full", "a.bin:after=99999999999999999999999"}) {
    try {
      SinkFaultFor(bad, "/x/a.bin");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("SEATWIN_FAULT_INJECT"), std::string::npos) << e.what();
    }
  }
}

TEST(SinkFault, AfterNBytesFailsAtTheNthByteWithEnospcAndLeavesNothing) {
  const fs::path dir = TempDir("after");
  const std::size_t block = std::size_t{4} << 20;
  const std::string bytes = Pattern(2 * block + 3000);  // two whole O_DIRECT blocks and a partial one
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, block, block + 1, bytes.size() - 1}) {
    const fs::path p = dir / "data.bin";
    ScopedFault fault("data.bin:after=" + std::to_string(n));
    const std::string error = WriteThrough(p, bytes);
    EXPECT_NE(error.find(p.string()), std::string::npos) << n << ": " << error;
    EXPECT_NE(error.find("write failed: No space left on device"), std::string::npos) << n << ": " << error;
    EXPECT_FALSE(fs::exists(p)) << n;
    EXPECT_FALSE(fs::exists(p.string() + ".tmp")) << n;
  }
  // the whole file fits: written, byte for byte
  ScopedFault fault("data.bin:after=" + std::to_string(bytes.size()));
  EXPECT_EQ(WriteThrough(dir / "data.bin", bytes), "");
  std::ifstream in(dir / "data.bin", std::ios::binary);
  std::ostringstream got;
  got << in.rdbuf();
  EXPECT_TRUE(got.str() == bytes);
}

TEST(SinkFault, KthFlushFailsOnlyWhenTheFileHasAKthBlock) {
  const fs::path dir = TempDir("flush");
  const std::string bytes = Pattern((std::size_t{4} << 20) + 10);  // one whole block, then 10 bytes at Close
  for (const int k : {1, 2}) {
    ScopedFault fault("data.bin:flush=" + std::to_string(k));
    const std::string error = WriteThrough(dir / "data.bin", bytes);
    EXPECT_NE(error.find("write failed: No space left on device"), std::string::npos) << k << ": " << error;
    EXPECT_FALSE(fs::exists(dir / "data.bin")) << k;
    EXPECT_FALSE(fs::exists(dir / "data.bin.tmp")) << k;
  }
  ScopedFault fault("data.bin:flush=3");
  EXPECT_EQ(WriteThrough(dir / "data.bin", bytes), "");
  EXPECT_EQ(fs::file_size(dir / "data.bin"), bytes.size());
}

TEST(SinkFault, CloseFailureAfterEveryByteLeavesNothingAndSaysSo) {
  const fs::path dir = TempDir("close");
  ScopedFault fault("manifest.json:close");
  const std::string error = WriteThrough(dir / "manifest.json", "{\"complete\": true}\n");
  EXPECT_NE(error.find("write failed on close: No space left on device"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir / "manifest.json"));
  EXPECT_FALSE(fs::exists(dir / "manifest.json.tmp"));
  // through the helper every small file of a run uses, too
  EXPECT_THROW(WriteFileAtomically(dir / "manifest.json", "{}"), InputError);
  EXPECT_FALSE(fs::exists(dir / "manifest.json"));
  // another file is not touched by the fault
  EXPECT_EQ(WriteThrough(dir / "other.json", "{}"), "");
  EXPECT_TRUE(fs::exists(dir / "other.json"));
}

}  // namespace
}  // namespace seatwin::sim
