// libFuzzer target: the dataset readers of sim/ (docs/dataset.md). The first byte picks the reader
// (kReaders, modulo their count); the rest is the file. Anything but an InputError escaping or a sanitizer
// report is a crash.
#include <cstdint>
#include <string>

#include "sim/dataset.h"
#include "sim/error.h"
#include "sim/ply.h"
#include "sim/sensor_streams.h"

namespace {

using namespace seatwin::sim;
using Reader = void (*)(const std::string&);

// in the order of the seed corpus' first bytes (tests/fuzz/corpus/dataset/README.md)
constexpr Reader kReaders[] = {
    [](const std::string& s) { TrajectoryFromTum(s, "trajectory.tum"); },
    [](const std::string& s) { DvlFromCsv(s, "dvl.csv"); },
    [](const std::string& s) { AhrsFromCsv(s, "ahrs.csv"); },
    [](const std::string& s) { DepthFromCsv(s, "depth.csv"); },
    [](const std::string& s) { UsblFromCsv(s, "usbl.csv"); },
    [](const std::string& s) { GpsFromCsv(s, "gps.csv"); },
    [](const std::string& s) { PingsFromBinary(s, "pings.bin"); },
    [](const std::string& s) { PingTruthsFromBinary(s, "ping_truth.bin"); },
    [](const std::string& s) { PlyFromBinary(s, "map.ply"); },
    [](const std::string& s) { NominalCalibrationFromJson(s, "nominal.json"); },
    [](const std::string& s) { ManifestFromJson(s, "manifest.json"); },
    [](const std::string& s) { LaserStripesFromBinary(s, "stripes.bin"); },
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  constexpr std::size_t kCount = sizeof(kReaders) / sizeof(kReaders[0]);
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    kReaders[data[0] % kCount](bytes);
  } catch (const InputError&) {
  }
  return 0;
}
