# seatwin: the two commands of the README (`make demo`, `make test`) plus `make bench`.
# Each installs what is missing (Debian 12, apt-get), configures, builds Release, then runs.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DSEATWIN_WERROR=ON
DEMO_OUT ?= out/demo

.PHONY: all deps build demo test bench fuzz sanitize tsan-full clean

all: build

deps:
	bash tools/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j$(JOBS)

# run the main job on the embedded default scenario
demo: build
	$(BUILD)/tools/seatwin run --out $(DEMO_OUT) --overwrite --threads $(JOBS)
	@echo "demo outputs: $(abspath $(DEMO_OUT))  (report: $(abspath $(DEMO_OUT))/report/index.html)"

# every test (unit + integration); benchmarks are not built here
test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS) --timeout 600

# benchmarks (outside CI): installs benchmark-only packages, builds the bench targets, runs them
bench:
	bash tools/install-deps.sh --bench
	cmake -S . -B $(BUILD)-bench $(CMAKE_FLAGS) -DSEATWIN_BUILD_BENCH=ON -DSEATWIN_BUILD_TESTS=OFF
	cmake --build $(BUILD)-bench -j$(JOBS)
	bash tools/run-benchmarks.sh $(BUILD)-bench

# fuzzing and sanitizers (issue 25, docs/reliability.md): one clang build with ASan + UBSan + libFuzzer coverage;
# only the targets the fuzzers and the sanitizer subset need are built
SAN_BUILD ?= build-san
FUZZ_SECONDS ?= 60
SAN_FLAGS ?= -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG" \
  -DCMAKE_CXX_COMPILER=clang++-14 -DSEATWIN_SANITIZE=address,undefined -DSEATWIN_FUZZ=ON -DSEATWIN_WERROR=OFF
FUZZ_TARGETS = fuzz_scenario fuzz_gltf fuzz_dataset fuzz_mcap

# every fuzz target for FUZZ_SECONDS each (a crash, sanitizer report or leak fails)
fuzz: deps
	cmake -S . -B $(SAN_BUILD) $(SAN_FLAGS)
	cmake --build $(SAN_BUILD) -j$(JOBS) --target $(FUZZ_TARGETS)
	bash tests/fuzz/run.sh $(SAN_BUILD) $(FUZZ_SECONDS)

# the CI sanitizer job: the loaders under ASan + UBSan, 20 s per fuzzer, TSan on the worker pool (tests/fuzz/sanitize.sh)
sanitize: deps
	bash tests/fuzz/sanitize.sh $(SAN_BUILD) $(JOBS)

# TSan on a whole short run at --threads 2 (a local path, not CI: the TSan build of every module takes about an
# hour on 2 cores; tests/fuzz/tsan_full.sh, docs/reliability.md)
tsan-full: deps
	bash tests/fuzz/tsan_full.sh $(SAN_BUILD)-tsan $(JOBS)

clean:
	rm -rf $(BUILD) $(BUILD)-bench $(SAN_BUILD)
