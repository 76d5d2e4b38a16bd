# Tests of bench/: the benchmark workloads against the product's ray queries, and `seatwin bench …`
# forwarding to the seatwin-bench executable built next to seatwin.
seatwin_add_test(bench_ray_bench_test
  SOURCES ray_bench_test.cpp ../test_utils/analytic_meshes.cpp
  LIBS seatwin::bench seatwin::render
  LABELS unit)
seatwin_add_test(bench_cli_test
  SOURCES bench_cli_test.cpp ../test_utils/cli.cpp
  LIBS seatwin::sim
  LABELS integration)
add_dependencies(bench_cli_test seatwin seatwin-bench seatwin-study)
