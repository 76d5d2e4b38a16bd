// libFuzzer target: the glTF importer (scenes/gltf_io.h). The first byte picks the container (odd: a
// binary .glb, even: JSON .gltf); the rest is the file. External buffers resolve in a folder that does not
// exist. Anything but an InputError escaping or a sanitizer report is a crash.
#include <cstdint>
#include <string>

#include "scenes/gltf_io.h"
#include "sim/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool binary = (data[0] & 1) != 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    seatwin::scenes::ImportGltfBytes(bytes, binary, binary ? "fuzz.glb" : "fuzz.gltf", "/nonexistent-fuzz-dir");
  } catch (const seatwin::sim::InputError&) {
  }
  return 0;
}
