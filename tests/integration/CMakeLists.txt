# Integration tests drive the seatwin executable end to end.
seatwin_add_test(cli_test
  SOURCES
    cli_test.cpp
    determinism_test.cpp
    layering_test.cpp
    ../test_utils/cli.cpp
  LIBS seatwin::scenarios
  LABELS integration)
add_dependencies(cli_test seatwin)
