# seatwin: the two commands of the README (`make demo`, `make test`) plus `make bench`.
# Each installs what is missing (Debian 12, apt-get), configures, builds Release, then runs.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DSEATWIN_WERROR=ON
DEMO_OUT ?= out/demo

.PHONY: all deps build demo test bench clean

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

clean:
	rm -rf $(BUILD) $(BUILD)-bench
