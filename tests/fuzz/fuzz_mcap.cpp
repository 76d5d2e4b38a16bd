// libFuzzer target: the MCAP reader and the import's decoding (mcap/reader.h, mcap/import.h) with seatwin's
// own topic map. Anything but an InputError escaping or a sanitizer report is a crash.
#include <cstdint>
#include <string>

#include "mcap/export.h"
#include "mcap/import.h"
#include "sim/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // (seatwin's map parsed once: its YAML parse per input took most of the target's time)
  static const seatwin::mcap::TopicMap kTopics = seatwin::mcap::LoadTopicMap(seatwin::mcap::TopicsYaml(),
                                                                             "topics.yaml");
  try {
    seatwin::mcap::DecodeMcap(std::string(reinterpret_cast<const char*>(data), size), kTopics, "fuzz.mcap");
  } catch (const seatwin::sim::InputError&) {
  }
  return 0;
}
