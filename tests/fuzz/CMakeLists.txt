# tests/fuzz: the hostile-input limits (issue 25, docs/reliability.md), the fuzz targets' regression inputs,
# and (SEATWIN_FUZZ=ON, clang) the libFuzzer targets themselves.
seatwin_add_test(fuzz_hostile_inputs_test SOURCES hostile_inputs_test.cpp
  LIBS seatwin::scenarios seatwin::scenes LABELS unit)
