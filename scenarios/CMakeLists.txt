# seatwin::scenarios — layer 4: the scenario schema, strict YAML loading/saving (yaml-cpp, private), the run loop.
seatwin_add_module(scenarios
  SOURCES
    yaml_archive.cpp
    scenario.cpp
    runner.cpp
  PUBLIC_LIBS seatwin::sensors seatwin::vehicle seatwin::slam seatwin::render seatwin::scenes seatwin::sim
  PRIVATE_LIBS yaml-cpp nlohmann_json::nlohmann_json)
