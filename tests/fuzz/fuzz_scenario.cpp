// libFuzzer target: the scenario loader (YAML → config → Validate) and its round trip: a scenario that
// loads saves to YAML that loads to an equal scenario (scenarios/scenario.h). Anything but an InputError
// escaping, a sanitizer report or an unequal round trip is a crash.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "scenarios/scenario.h"
#include "sim/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using seatwin::scenarios::LoadScenarioString;
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  seatwin::scenarios::Scenario s;
  try {
    s = LoadScenarioString(yaml, "fuzz.yaml", "/nonexistent-fuzz-dir");
  } catch (const seatwin::sim::InputError&) {
    return 0;
  }
  const std::string saved = seatwin::scenarios::SaveScenario(s);
  const seatwin::scenarios::Scenario again = LoadScenarioString(saved, "resaved.yaml", "/nonexistent-fuzz-dir");
  if (!(again == s)) {
    // what differs, for the one who reproduces it: the two saves side by side
    std::fprintf(stderr, "round trip unequal\n--- saved\n%s\n--- saved again\n%s\n", saved.c_str(),
                 seatwin::scenarios::SaveScenario(again).c_str());
    std::abort();
  }
  return 0;
}
