// The dataset readers refuse what could poison a run: each rejection of docs/dataset.md ("Rejected records")
// is a located InputError (file:line:col or byte offset, the column, expected vs found), and a truncated or
// garbled input of any reader is an InputError, never a crash, a bad_alloc or a silent wrong record.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <utility>

#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/ply.h"
#include "sim/rng.h"

namespace seatwin::sim {
namespace {

namespace fs = std::filesystem;

// the message of the InputError `f` throws ("no error", or the other exception's name, when it does not)
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not an InputError: ") + e.what();
  }
  return "no error";
}

// `text` with field `field` (0-based) of line `line` (1-based) replaced by `value`; *col gets its column
std::string WithField(const std::string& text, int line, int field, const std::string& value, int* col) {
  std::size_t at = 0;
  for (int l = 1; l < line; ++l) at = text.find('\n', at) + 1;
  for (int f = 0; f < field; ++f) at = text.find(',', at) + 1;
  std::size_t end = at;
  while (end < text.size() && text[end] != ',' && text[end] != '\n') ++end;
  const std::size_t bol = text.rfind('\n', at - 1);
  *col = static_cast<int>(at - (bol == std::string::npos ? 0 : bol + 1)) + 1;
  return text.substr(0, at) + value + text.substr(end);
}

std::vector<DvlSample> SomeDvl(int n) {
  std::vector<DvlSample> dvl(n);
  for (int i = 0; i < n; ++i) {
    Rng rng(2, StreamId("dvl"), i);
    dvl[i].t_ns = 200'000'000ll * i;
    dvl[i].valid = i % 3 != 1;
    dvl[i].v_S = {rng.Normal(), rng.Normal(), rng.Normal()};
    dvl[i].altitude_m = rng.Uniform(1, 30);
    for (int b = 0; b < 4; ++b) {
      dvl[i].beam_range_m[b] = static_cast<float>(rng.Uniform(1, 40));
      dvl[i].beam_velocity_mps[b] = static_cast<float>(rng.Normal());
      dvl[i].beam_valid[b] = 1;
    }
  }
  return dvl;
}

std::vector<MbesPing> SomePings(int n, int beams) {
  std::vector<MbesPing> pings(n);
  for (int i = 0; i < n; ++i) {
    auto& p = pings[i];
    p.t_ns = 250'000'000ll * i;
    p.ping_index = i;
    p.p_BS_B = {0.5, 0, 0.3};
    for (int b = 0; b < beams; ++b) {
      p.beam_angle_rad.push_back(-1.0f + 0.1f * b), p.range_m.push_back(10.f + b), p.valid.push_back(b != 2);
      p.intensity_db.push_back(-30.f), p.sigma_range_m.push_back(0.02f), p.sigma_angle_rad.push_back(0.01f);
    }
  }
  return pings;
}

std::vector<MbesPingTruth> SomeTruths(int n, int beams) {
  std::vector<MbesPingTruth> truths(n);
  for (int i = 0; i < n; ++i) {
    auto& t = truths[i];
    t.t_ns = 250'000'000ll * i, t.ping_index = i, t.X_WB = MakePose(1, 2, 3, 0.1, 0.2, 0.3);
    for (int b = 0; b < beams; ++b)
      t.true_range_m.push_back(10.f + b), t.hit_W.emplace_back(1.f, 2.f, 30.f), t.object_id.push_back(b % 2 - 1);
  }
  return truths;
}

template <class T>
void PutAt(std::string* bytes, std::size_t at, T v) {
  std::memcpy(bytes->data() + at, &v, sizeof(T));
}

// ---------------------------------------------------------------- CSV

TEST(DatasetValidation, NanInADvlFieldIsRefusedAtItsLineAndColumn) {
  const std::string text = DvlToCsv(SomeDvl(5));
  int col = 0;
  const std::string bad = WithField(text, 4, 3, "nan", &col);  // row 3's vx_S_mps
  EXPECT_EQ(col, 17);
  EXPECT_EQ(ErrorOf([&] { DvlFromCsv(bad, "dvl.csv"); }),
            "dvl.csv:4:17: key 'vx_S_mps': expected a finite number, found 'nan'");
  // the same in every numeric column, in any spelling of a non-finite value
  for (int field = 3; field < 15; ++field)
    for (const char* v : {"nan", "-nan", "NaN", "inf", "-inf", "infinity", "1e400"}) {
      const std::string b = WithField(text, 3, field, v, &col);
      const std::string e = ErrorOf([&] { DvlFromCsv(b, "dvl.csv"); });
      EXPECT_NE(e.find("dvl.csv:3:" + std::to_string(col) + ": key '"), std::string::npos) << e;
      EXPECT_NE(e.find("expected a finite number, found '" + std::string(v) + "'"), std::string::npos) << e;
    }
}

TEST(DatasetValidation, InfInAnAhrsFieldIsRefused) {
  std::vector<AhrsSample> ahrs(3);
  for (int i = 0; i < 3; ++i) ahrs[i] = {50'000'000ll * i, {0.1, 0.2, 0.3}, {0.01, 0.02, 0.03}};
  int col = 0;
  const std::string bad = WithField(AhrsToCsv(ahrs), 3, 6, "inf", &col);
  EXPECT_EQ(ErrorOf([&] { AhrsFromCsv(bad, "ahrs.csv"); }),
            "ahrs.csv:3:" + std::to_string(col) + ": key 'wz_S_radps': expected a finite number, found 'inf'");
}

TEST(DatasetValidation, AFlagOtherThanZeroOrOneIsRefused) {
  const std::string text = DvlToCsv(SomeDvl(3));
  int col = 0;
  for (const char* v : {"nan", "2", "0.5", "-1", ""}) {
    const std::string bad = WithField(text, 2, 1, v, &col);  // valid
    EXPECT_EQ(ErrorOf([&] { DvlFromCsv(bad, "dvl.csv"); }),
              "dvl.csv:2:13: key 'valid': expected 0 or 1, found '" + std::string(v) + "'");
  }
  const std::string bad = WithField(text, 3, 18, "nan", &col);  // ok3
  EXPECT_EQ(ErrorOf([&] { DvlFromCsv(bad, "dvl.csv"); }),
            "dvl.csv:3:" + std::to_string(col) + ": key 'ok3': expected 0 or 1, found 'nan'");
}

TEST(DatasetValidation, NonMonotonicTimeStampsAreRefused) {
  const std::string text =
      "t_s,pressure_pa,depth_m\n0.000000000,101325,0\n1.000000000,101400,1\n0.900000000,101500,2\n";
  EXPECT_EQ(ErrorOf([&] { DepthFromCsv(text, "depth.csv"); }),
            "depth.csv:4:1: key 't_s': expected a time later than line 3's 1.000000000 (time stamps must increase), "
            "found 0.900000000");
}

TEST(DatasetValidation, ADuplicatedRecordIsRefused) {
  std::vector<UsblFix> usbl(3);
  for (int i = 0; i < 3; ++i) usbl[i] = {2'000'000'000ll * i, true, 50.0, 0.1, 0.2, {1, 2, 3}};
  std::string text = UsblToCsv(usbl);
  text += text.substr(text.rfind('\n', text.size() - 2) + 1);  // the last row again
  EXPECT_EQ(ErrorOf([&] { UsblFromCsv(text, "usbl.csv"); }),
            "usbl.csv:5:1: key 't_s': expected a time later than line 4's 4.000000000, found the same time again "
            "(a duplicated record)");
}

TEST(DatasetValidation, ATruncatedCsvIsRefused) {
  const std::string text = DvlToCsv(SomeDvl(4));
  // a short last row (cut after a comma, with its newline) names the first missing column
  const std::string short_row = text.substr(0, text.rfind('\n', text.size() - 2) + 1) + "0.600000000,1,0,0.5\n";
  EXPECT_EQ(ErrorOf([&] { DvlFromCsv(short_row, "dvl.csv"); }),
            "dvl.csv:5:1: key 'CSV row': expected 19 fields, found 4 (the row ends before column 'vy_S_mps')");
  // a file cut anywhere in its last row (no final newline) is truncated, even where the fields still parse
  const std::size_t last = text.rfind('\n', text.size() - 2) + 1;
  for (std::size_t cut = last + 1; cut < text.size(); ++cut) {
    const std::string e = ErrorOf([&] { DvlFromCsv(text.substr(0, cut), "dvl.csv"); });
    EXPECT_EQ(e, "dvl.csv:5:" + std::to_string(cut - last + 1) +
                     ": key 'CSV row': expected a newline ending the row, found the end of the file (the file is "
                     "truncated)")
        << cut;
  }
  // a cut at a row boundary leaves whole rows (nothing to detect); an empty file and a foreign header are refused
  EXPECT_EQ(DvlFromCsv(text.substr(0, last), "dvl.csv").size(), 3u);
  EXPECT_EQ(ErrorOf([&] { DvlFromCsv("", "dvl.csv"); }).rfind("dvl.csv: key 'CSV header'", 0), 0u);
  EXPECT_EQ(ErrorOf([&] { DepthFromCsv("t,p,d\n", "depth.csv"); }),
            "depth.csv:1:1: key 'CSV header': expected 't_s,pressure_pa,depth_m', found 't,p,d'");
}

TEST(DatasetValidation, ATimeBeyondTheTimeRangeIsRefusedWithoutOverflow) {
  EXPECT_THROW(ParseSeconds("99999999999999999999.5"), InputError);
  EXPECT_THROW(ParseSeconds("9223372037"), InputError);
  EXPECT_EQ(ParseSeconds("9223372035.5"), 9'223'372'035'500'000'000ll);
  const std::string text = "t_s,pressure_pa,depth_m\n123456789012345678901234567890,1,2\n";
  EXPECT_EQ(ErrorOf([&] { DepthFromCsv(text, "depth.csv"); }),
            "depth.csv:2:1: key 't_s': expected a time in seconds (up to 9 decimals), found "
            "'123456789012345678901234567890'");
}

TEST(DatasetValidation, WhatTheWritersEmitIsAccepted) {
  // an invalid DVL sample (zeros), subnormal and huge finite numbers, CRLF, blank lines
  std::vector<DvlSample> dvl = SomeDvl(4);
  dvl[1] = DvlSample{};
  dvl[1].t_ns = 200'000'000;
  dvl[2].v_S.x() = 4.9e-324, dvl[2].altitude_m = 1.7e308;
  EXPECT_EQ(DvlFromCsv(DvlToCsv(dvl), "dvl.csv"), dvl);
  EXPECT_EQ(DepthFromCsv("t_s,pressure_pa,depth_m\r\n0.0,1,2\r\n\n0.1,1e-400,3\r\n", "depth.csv").size(), 2u);
}

// ---------------------------------------------------------------- TUM

TEST(DatasetValidation, TumRowsAreLocatedAndOrdered) {
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("0.0 1 2 3 0 0 0 1\n1.0 1 nan 3 0 0 0 1\n", "t.tum"); }),
            "t.tum:2:7: key 'y_m': expected a finite number, found 'nan'");
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("0.0 1 2 3 0 0 0 1\n1.0 1 2 3 0 0 0\n", "t.tum"); }),
            "t.tum:2:16: key 'qw': expected 8 fields 't x y z qx qy qz qw', found 7");
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("0.0 1 2 3 0 0 0 1\n0.0 1 2 3 0 0 0 1\n", "t.tum"); }),
            "t.tum:2:1: key 't_s': expected a time later than line 1's 0.000000000, found the same time again (a "
            "duplicated record)");
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("# c\n2.0 1 2 3 0 0 0 1\n  1.5 1 2 3 0 0 0 1\n", "t.tum"); }),
            "t.tum:3:3: key 't_s': expected a time later than line 2's 2.000000000 (time stamps must increase), "
            "found 1.500000000");
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("0.5 1 2 3 0 0 0 0\n", "t.tum"); }),
            "t.tum:1:1: key 'qx qy qz qw': expected a unit quaternion (norm 1 ± 0.1), found norm 0");
  EXPECT_EQ(ErrorOf([] { TrajectoryFromTum("0.5 1 2 3 0 0 0 1e400\n", "t.tum"); }),
            "t.tum:1:17: key 'qw': expected a finite number, found '1e400'");
}

// ---------------------------------------------------------------- binary pings

TEST(DatasetValidation, ABinaryPingHeaderClaimingHugeBeamCountsDoesNotAllocate) {
  std::string bytes = PingsToBinary(SomePings(2, 4));
  PutAt<std::uint32_t>(&bytes, 8 + 20, 0xFFFFFFFFu);  // record 0's n
  EXPECT_EQ(ErrorOf([&] { PingsFromBinary(bytes, "pings.bin"); }),
            "pings.bin: byte 28 (record 0): key 'n': expected 4294967295 items of 21 bytes before the end of the "
            "file, found " +
                std::to_string(bytes.size() - 88) + " bytes (the file is truncated, or the count is garbled)");
  std::string truth = PingTruthsToBinary(SomeTruths(2, 4));
  PutAt<std::uint32_t>(&truth, 8 + 16, 0xFFFFFFFFu);  // today: 4e9 hit points allocated before any check
  EXPECT_EQ(ErrorOf([&] { PingTruthsFromBinary(truth, "mbes_truth.bin"); }),
            "mbes_truth.bin: byte 24 (record 0): key 'n': expected 4294967295 items of 20 bytes before the end of the "
            "file, found " +
                std::to_string(truth.size() - 132) + " bytes (the file is truncated, or the count is garbled)");
}

TEST(DatasetValidation, ATruncatedBinaryStreamIsRefusedAtEveryCut) {
  const std::string pings = PingsToBinary(SomePings(3, 5)), truths = PingTruthsToBinary(SomeTruths(3, 5));
  const std::size_t ping_bytes = 80 + 21 * 5, truth_bytes = 124 + 20 * 5;
  for (std::size_t cut = 0; cut < pings.size(); ++cut) {
    const std::string e = ErrorOf([&] { PingsFromBinary(pings.substr(0, cut), "pings.bin"); });
    if (cut < 8) {
      EXPECT_EQ(e, "pings.bin: key 'file header': expected magic 'SWPING1', found something else") << cut;
    } else if ((cut - 8) % ping_bytes == 0) {
      EXPECT_EQ(e, "no error") << cut;  // whole records (a count of them is not stored)
    } else {
      EXPECT_NE(e.find("pings.bin: byte "), std::string::npos) << e;
      EXPECT_NE(e.find("(record " + std::to_string((cut - 8) / ping_bytes) + ")"), std::string::npos) << e;
      EXPECT_NE(e.find("(the file is truncated"), std::string::npos) << e;
    }
  }
  for (std::size_t cut = 9; cut < truths.size(); ++cut) {
    const std::string e = ErrorOf([&] { PingTruthsFromBinary(truths.substr(0, cut), "t.bin"); });
    if ((cut - 8) % truth_bytes != 0) {
      EXPECT_NE(e.find("(the file is truncated"), std::string::npos) << cut << e;
    }
  }
  // trailing bytes that are not a whole record
  EXPECT_EQ(ErrorOf([&] { PingsFromBinary(pings + "xyz", "pings.bin"); }),
            "pings.bin: byte " + std::to_string(pings.size()) +
                " (record 3): key 'record': expected 80 more bytes, found 3 before the end of the file (the file is "
                "truncated)");
}

TEST(DatasetValidation, NonFiniteOrUnorderedPingsAreRefused) {
  const auto pings = SomePings(3, 5);
  const std::size_t rec = 80 + 21 * 5;  // record k starts at 8 + k·rec; range_m[i] at +80 + 4·5 + 4i
  const auto error = [&](const std::function<void(std::vector<MbesPing>*)>& edit) {
    auto p = pings;
    edit(&p);
    return ErrorOf([&] { PingsFromBinary(PingsToBinary(p), "pings.bin"); });
  };
  EXPECT_EQ(error([](auto* p) { (*p)[1].range_m[3] = NAN; }),
            "pings.bin: byte " + std::to_string(8 + rec + 80 + 20 + 12) +
                " (record 1): key 'range_m[3]': expected a finite number (the beam is valid), found nan");
  EXPECT_EQ(error([](auto* p) { (*p)[1].sigma_range_m[0] = -0.1f; }).substr(0, 10), "pings.bin:");
  EXPECT_NE(
      error([](auto* p) { (*p)[1].sigma_range_m[0] = -0.1f; }).find("key 'sigma_range_m[0]': expected a value >= 0"),
      std::string::npos);
  EXPECT_NE(
      error([](auto* p) { (*p)[2].beam_angle_rad[4] = INFINITY; }).find("key 'beam_angle_rad[4]': expected a finite"),
      std::string::npos);
  EXPECT_NE(error([](auto* p) { (*p)[0].valid[1] = 7; }).find("key 'valid[1]': expected 0 or 1, found 7"),
            std::string::npos);
  EXPECT_NE(error([](auto* p) { (*p)[2].p_BS_B.y() = NAN; }).find("(record 2): key 'p_BS_B[1]': expected a finite"),
            std::string::npos);
  EXPECT_NE(error([](auto* p) { (*p)[2].q_BS.coeffs().setZero(); }).find("key 'q_BS': expected a unit quaternion"),
            std::string::npos);
  EXPECT_EQ(error([](auto* p) { (*p)[2].t_ns = (*p)[1].t_ns; }),
            "pings.bin: byte " + std::to_string(8 + 2 * rec) +
                " (record 2): key 't_ns': expected a time later than the previous record's 0.250000000 s, found the "
                "same time again (a duplicated record)");
  EXPECT_NE(error([](auto* p) { (*p)[2].t_ns = 1; }).find("(time stamps must increase), found 0.000000001 s"),
            std::string::npos);
  EXPECT_NE(error([](auto* p) { (*p)[2].ping_index = 1; })
                .find("key 'ping_index': expected an index above the "
                      "previous record's 1, found 1 again"),
            std::string::npos);
  // the documented tolerance: what an invalid beam carries besides its angle is not read
  EXPECT_EQ(error([](auto* p) { (*p)[1].range_m[2] = NAN, (*p)[1].sigma_range_m[2] = -INFINITY; }), "no error");
}

TEST(DatasetValidation, NonFinitePingTruthsAreRefused) {
  auto t = SomeTruths(2, 3);
  t[1].hit_W[2].z() = NAN;
  EXPECT_NE(ErrorOf([&] {
              PingTruthsFromBinary(PingTruthsToBinary(t), "t.bin");
            }).find("t.bin: byte " + std::to_string(8 + 184 + 124 + 12 + 24) + " (record 1): key 'hit_W[2]'"),
            std::string::npos);
  t = SomeTruths(2, 3);
  t[0].X_WB[4] = INFINITY;
  EXPECT_NE(ErrorOf([&] {
              PingTruthsFromBinary(PingTruthsToBinary(t), "t.bin");
            }).find("(record 0): key 'X_WB[4]': expected a finite number, found inf"),
            std::string::npos);
  t = SomeTruths(2, 3);
  t[0].object_id[0] = -5;
  EXPECT_NE(ErrorOf([&] {
              PingTruthsFromBinary(PingTruthsToBinary(t), "t.bin");
            }).find("key 'object_id[0]': expected an id >= -1, found -5"),
            std::string::npos);
}

// ---------------------------------------------------------------- garbled input of every reader

TEST(DatasetValidation, GarbledInputIsAnInputErrorForEveryReader) {
  const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> readers = {
      {DvlToCsv(SomeDvl(4)), [](const std::string& s) { DvlFromCsv(s, "f"); }},
      {PingsToBinary(SomePings(3, 6)), [](const std::string& s) { PingsFromBinary(s, "f"); }},
      {PingTruthsToBinary(SomeTruths(3, 6)), [](const std::string& s) { PingTruthsFromBinary(s, "f"); }},
      {TrajectoryToTum({{0, MakePose(1, 2, 3, 0.1, 0.2, 0.3), {}}, {10, MakePose(1, 2, 3, 0, 0, 0), {}}}),
       [](const std::string& s) { TrajectoryFromTum(s, "f"); }},
      {NominalCalibrationToJson(NominalCalibration{}),
       [](const std::string& s) { NominalCalibrationFromJson(s, "f"); }},
      {ManifestToJson(Manifest{}), [](const std::string& s) { ManifestFromJson(s, "f"); }},
      {PlyToBinary(PlyTable{{{"x", {1, 2}}, {"y", {3, 4}}}, {{"id", {5, 6}}}, {}}),
       [](const std::string& s) { PlyFromBinary(s, "f"); }},
  };
  Rng rng(9, StreamId("garble"), 0);
  for (const auto& reader : readers) {
    const auto& [good, read_binding] = reader;
    const auto& read = read_binding;  // (clang 14 cannot capture a structured binding: the sanitizer build)
    for (int trial = 0; trial < 400; ++trial) {
      std::string s = good;
      const int flips = 1 + trial % 4;
      for (int k = 0; k < flips; ++k) {
        const auto at = static_cast<std::size_t>(rng.Uniform(0, static_cast<double>(s.size())));
        s[std::min(at, s.size() - 1)] = static_cast<char>(static_cast<unsigned char>(rng.Uniform(0, 256)));
      }
      if (trial % 5 == 0) s.resize(static_cast<std::size_t>(rng.Uniform(0, static_cast<double>(s.size()))));
      const std::string e = ErrorOf([&] { read(s); });
      EXPECT_TRUE(e == "no error" || e.rfind("f:", 0) == 0) << e;
    }
  }
}

TEST(DatasetValidation, APlyHeaderClaimingHugeRowCountsDoesNotAllocate) {
  const std::string ply = PlyToBinary(PlyTable{{{"x", {1, 2}}}, {}, {}});
  for (const char* n : {"18446744073709551615", "1537228672809129302", "1000000000000"}) {
    std::string bad = ply;
    bad.replace(bad.find("vertex 2"), 8, std::string("vertex ") + n);
    EXPECT_EQ(ErrorOf([&] { PlyFromBinary(bad, "m.ply"); }).rfind("m.ply: truncated PLY body", 0), 0u) << n;
  }
  // rows announced without any column: nothing to read them into (today: an empty table, no error)
  const std::string none = "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nend_header\n";
  EXPECT_EQ(ErrorOf([&] { PlyFromBinary(none, "m.ply"); }).rfind("m.ply: truncated PLY body", 0), 0u);
}

// ---------------------------------------------------------------- JSON and the run directory

TEST(DatasetValidation, JsonWithNumbersBeyondDoubleOrRepeatedKeysIsRefused) {
  NominalCalibration c;
  std::string json = NominalCalibrationToJson(c);
  json.replace(json.find("1500.0"), 6, "1e999");  // today: a json::out_of_range escapes (exit 3)
  EXPECT_EQ(ErrorOf([&] { NominalCalibrationFromJson(json, "nominal.json"); }).rfind("nominal.json: syntax error", 0),
            0u);
  Manifest m;
  m.complete = false;
  std::string text = ManifestToJson(m);
  text.insert(text.rfind('}'), ", \"complete\": true\n");
  EXPECT_EQ(ErrorOf([&] { ManifestFromJson(text, "manifest.json"); }),
            "manifest.json: key 'complete': expected each key once in an object, found it twice (which one holds?)");
  json = NominalCalibrationToJson(c);
  json.replace(json.find("\"initial_position_sigma_m\": 0.0"), 31, "\"initial_position_sigma_m\": -1.0");
  EXPECT_NE(ErrorOf([&] {
              NominalCalibrationFromJson(json, "nominal.json");
            }).find("key 'initial_position_sigma_m': expected a σ >= 0, found -1"),
            std::string::npos);
  c.noise["dvl"]["velocity_mps"] = INFINITY;  // written as null
  EXPECT_NE(ErrorOf([&] {
              NominalCalibrationFromJson(NominalCalibrationToJson(c), "nominal.json");
            }).find("key 'noise': expected a value of the right type"),
            std::string::npos);
}

// nlohmann's get<T>() static_casts a number to T: -5 as an unsigned seed, or 1e300 as an int64 count, was
// undefined behaviour (UBSan; found by fuzz_dataset in CI, tests/fuzz/regressions/dataset/manifest_seed_of_minus_5)
TEST(DatasetValidation, JsonNumbersThatDoNotFitTheirTypeAreRefused) {
  Manifest m;
  m.random_seed = 7;
  m.warnings["clipped"] = 3;
  const std::string good = ManifestToJson(m);
  EXPECT_EQ(ManifestFromJson(good, "manifest.json").random_seed, 7u);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  // {written, as the message quotes it}
  const std::pair<std::string, std::string> seeds[] = {{"-5", "-5"},
                                                       {"2.5", "2.5"},
                                                       {"1e300", "1e+300"},
                                                       {"18446744073709551616", "1.8446744073709552e+19"},
                                                       {"true", "true"}};
  for (const auto& written : seeds) {  // (no structured binding: clang 14 cannot capture one in a lambda)
    const std::string& seed = written.first;
    const std::string& quoted = written.second;
    EXPECT_EQ(
        ErrorOf([&] { ManifestFromJson(with("\"random_seed\": 7", "\"random_seed\": " + seed), "manifest.json"); }),
        "manifest.json: key 'random_seed': expected a value of the right type, found " + quoted);
  }
  for (const char* count : {"1e300", "-9.5", "9223372036854775808"})
    EXPECT_NE(ErrorOf([&] {
                ManifestFromJson(with("\"clipped\": 3", std::string("\"clipped\": ") + count), "manifest.json");
              }).find("key 'warnings': expected a value of the right type"),
              std::string::npos)
        << count;
  // the edges that fit are read exactly
  EXPECT_EQ(ManifestFromJson(with("\"random_seed\": 7", "\"random_seed\": 18446744073709551615"), "m.json").random_seed,
            18446744073709551615u);
  EXPECT_EQ(
      ManifestFromJson(with("\"clipped\": 3", "\"clipped\": -9223372036854775808"), "m.json").warnings.at("clipped"),
      std::numeric_limits<std::int64_t>::min());
}

class RunDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("seatwin_validation_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "sensors/depth");
    fs::create_directories(dir_ / "sensors/dvl");
    WriteFile(dir_ / "sensors/depth/depth.csv", "t_s,pressure_pa,depth_m\n0.000000000,101325,0\n");
    WriteFile(dir_ / "sensors/dvl/dvl.csv", DvlToCsv(SomeDvl(3)));
    manifest_.complete = true;
    manifest_.streams = {"sensors/depth/depth.csv", "sensors/dvl/dvl.csv"};
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteManifest() { WriteFile(dir_ / "manifest.json", ManifestToJson(manifest_)); }
  std::string ManifestPath() const { return (dir_ / "manifest.json").string(); }
  // "path:line:col" of the first occurrence of `needle` in the manifest
  std::string At(const std::string& needle) const {
    const std::string text = ReadFile(dir_ / "manifest.json");
    const std::size_t at = text.find(needle), bol = text.rfind('\n', at);
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    return ManifestPath() + ":" + std::to_string(line) + ":" + std::to_string(at - bol);
  }
  fs::path dir_;
  sim::Manifest manifest_;
};

TEST_F(RunDir, ACompleteRunLoads) {
  manifest_.streams.push_back("truth/trajectory.tum");  // listed, absent: a dataset shared without its truth
  WriteManifest();
  const Dataset d = LoadDataset(dir_);
  EXPECT_EQ(d.depth.size(), 1u);
  EXPECT_EQ(d.dvl.size(), 3u);
}

TEST_F(RunDir, AStreamListedButMissingIsRefused) {
  WriteManifest();
  fs::remove(dir_ / "sensors/dvl/dvl.csv");  // today: loaded without its DVL records, no error
  EXPECT_EQ(ErrorOf([&] { LoadDataset(dir_); }),
            At("\"sensors/dvl/dvl.csv\"") +
                ": key 'streams': expected the listed file 'sensors/dvl/dvl.csv' in the run, found no such file (the "
                "run is incomplete)");
  fs::create_directories(dir_ / "sensors/dvl/dvl.csv");
  EXPECT_NE(ErrorOf([&] { LoadDataset(dir_); }).find("found something other than a file"), std::string::npos);
}

TEST_F(RunDir, AStreamOutsideTheRunIsRefused) {
  manifest_.streams.push_back("../elsewhere/dvl.csv");
  WriteManifest();
  EXPECT_EQ(ErrorOf([&] { LoadDataset(dir_); }),
            At("\"../elsewhere") +
                ": key 'streams': expected paths relative to the run, inside it, found "
                "'../elsewhere/dvl.csv'");
}

TEST_F(RunDir, AnIncompleteManifestIsRefused) {
  manifest_.complete = false;
  WriteManifest();
  EXPECT_EQ(ErrorOf([&] { LoadDataset(dir_); }),
            At("\"complete\"") +
                ": key 'complete': expected true (a finished run), found false (the run was "
                "interrupted or is still being written)");
}

TEST_F(RunDir, APoisonedStreamIsRefusedThroughLoadDataset) {
  WriteManifest();
  int col = 0;
  WriteFile(dir_ / "sensors/dvl/dvl.csv", WithField(DvlToCsv(SomeDvl(3)), 3, 6, "nan", &col));
  EXPECT_EQ(ErrorOf([&] { LoadDataset(dir_); }), (dir_ / "sensors/dvl/dvl.csv").string() + ":3:" + std::to_string(col) +
                                                     ": key 'altitude_m': expected a finite number, found 'nan'");
}

}  // namespace
}  // namespace seatwin::sim
