# The embedded default scenario: what `seatwin run` (and `make demo`) runs without a file.
schema_version: 1
random_seed: 42
name: default
description: "Short default run: the vehicle surveys the default seabed."
duration_s: 60.0
truth_rate_hz: 100.0
