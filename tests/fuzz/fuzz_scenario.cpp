// libFuzzer target: the scenario loader (YAML → config → Validate) and its round trip: a scenario that
// loads saves to YAML that loads to an equal scenario (scenarios/scenario.h). Anything but an InputError
// escaping, a sanitizer report or an unequal round trip is a crash.
#include <cstdint>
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
  const seatwin::scenarios::Scenario again = LoadScenarioString(seatwin::scenarios::SaveScenario(s), "resaved.yaml",
                                                                "/nonexistent-fuzz-dir");
  if (!(again == s)) std::abort();
  return 0;
}
