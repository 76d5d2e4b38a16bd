#include "sim/byte_sink.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sim/error.h"
#include "sim/ply.h"

namespace seatwin::sim {
namespace {

namespace fs = std::filesystem;

// a deterministic byte pattern of n bytes
std::string Pattern(std::size_t n) {
  std::string s(n, '\0');
  std::uint32_t x = 12345;
  for (auto& c : s) {
    x = x * 1664525u + 1013904223u;
    c = static_cast<char>(x >> 24);
  }
  return s;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("seatwin_byte_sink_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(ByteSink, StringSinkKeepsEveryByteInOrderAcrossBufferBoundaries) {
  // writes of odd sizes straddle the 64 KiB buffer many times, one write is larger than the buffer
  const std::string data = Pattern(3 * 65536 + 777);
  for (std::size_t step :
       {std::size_t{1}, std::size_t{7}, std::size_t{4096}, std::size_t{65535}, std::size_t{200000}}) {
    StringSink s;
    for (std::size_t at = 0; at < data.size(); at += step) s.Write(data.data() + at, std::min(step, data.size() - at));
    EXPECT_EQ(s.Take(), data) << "step " << step;
  }
}

TEST(ByteSink, FileSinkWritesExactlyTheBytesForSizesAroundItsBlocks) {
  // 0 bytes, below a page, one page, the 4 MiB block exactly and ±1, several blocks and a tail (direct I/O)
  const fs::path dir = TempDir("sizes");
  const std::size_t block = std::size_t{4} << 20;
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{4096}, block - 1, block,
                        block + 1, 2 * block + 12345}) {
    const std::string data = Pattern(n);
    const fs::path p = dir / fs::path(std::to_string(n)).replace_extension(".bin");
    FileSink out(p);
    // in uneven pieces
    for (std::size_t at = 0; at < n; at += 1000003) out.Write(data.data() + at, std::min<std::size_t>(1000003, n - at));
    EXPECT_FALSE(fs::exists(p)) << "visible before Close";
    out.Close();
    ASSERT_TRUE(fs::exists(p));
    EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
    EXPECT_EQ(fs::file_size(p), n);
    EXPECT_TRUE(Slurp(p) == data) << n << " bytes differ";
  }
  fs::remove_all(dir);
}

TEST(ByteSink, FileSinkNotClosedLeavesNothingBehind) {
  const fs::path dir = TempDir("abandoned");
  const fs::path p = dir / "half.bin";
  {
    FileSink out(p);
    const std::string data = Pattern(std::size_t{9} << 20);
    out.Write(data.data(), data.size());  // (blocks already on disk in the temporary file)
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_FALSE(fs::exists(p.string() + ".tmp"));
  fs::remove_all(dir);
}

TEST(ByteSink, FileSinkNamesTheFileItCannotOpen) {
  const fs::path dir = TempDir("unwritable");
  fs::create_directories(dir / "taken.bin.tmp");  // a directory where the temporary file must go
  try {
    FileSink out(dir / "taken.bin");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("taken.bin"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ByteSink, WriteFileAtomicallyReplacesAnOldFile) {
  const fs::path dir = TempDir("replace");
  WriteFileAtomically(dir / "a.txt", "old contents, longer than the new");
  WriteFileAtomically(dir / "a.txt", "new");
  EXPECT_EQ(Slurp(dir / "a.txt"), "new");
  fs::remove_all(dir);
}

TEST(PlyRowWriter, StreamsTheBytesOfTheDocumentedLayout) {
  // header text, then each row's floats and ints interleaved, little-endian (the layout PlyFromBinary reads)
  StringSink s;
  PlyRowWriter w(&s, {"x", "y"}, {"id"}, 2, {"a comment"});
  const float r0[2] = {1.5f, -2.0f}, r1[2] = {3.25f, 0.0f};
  const std::int32_t i0[1] = {7}, i1[1] = {-1};
  w.Row(r0, i0);
  w.Row(r1, i1);
  w.Finish();
  const std::string bytes = s.Take();
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment a comment\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty int id\nend_header\n";
  ASSERT_EQ(bytes.size(), header.size() + 2 * 12);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  float f;
  std::int32_t i;
  std::memcpy(&f, bytes.data() + header.size() + 4, 4);
  EXPECT_EQ(f, -2.0f);
  std::memcpy(&i, bytes.data() + header.size() + 20, 4);
  EXPECT_EQ(i, -1);
  const PlyTable t = PlyFromBinary(bytes, "mem");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ((*t.Float("x"))[1], 3.25f);
  EXPECT_EQ((*t.Int("id"))[0], 7);
}

TEST(PlyRowWriter, RefusesMoreRowsThanAnnounced) {
  StringSink s;
  PlyRowWriter w(&s, {"x"}, {}, 1);
  const float r[1] = {1.0f};
  w.Row(r, {});
  EXPECT_DEATH(w.Row(r, {}), "");
}

}  // namespace
}  // namespace seatwin::sim
