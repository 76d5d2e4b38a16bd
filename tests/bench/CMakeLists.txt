# Tests of the benchmark executable (seatwin-bench) and its helpers; filled by the renovation (issue 16).
