# doppel: the two commands of the README's quick start (`make demo`, `make test`) and the
# other ways to build and check it. Every target sets the machine up first (a quick no-op once
# done), so each works on a fresh Debian 12 machine.
SHELL := /bin/bash
JOBS ?= $(shell nproc)
export DOPPEL_SHARED ?= $(abspath ../shared)
DEMO_INPUT ?= $(DOPPEL_SHARED)/data/real/dance_1080p30.mp4
DEMO_TARGET ?= $(DOPPEL_SHARED)/data/real/apose/iper_001_11_1_0000.jpg

.PHONY: all setup build demo test bench bench-paper asan tsan fuzz format clean

all: build

setup:
	@scripts/bootstrap.sh

build: setup
	@cmake --preset release >/dev/null
	@cmake --build --preset release -j $(JOBS)
	@build/release/bin/doppel models convert -q

# The main job on the bundled default clip: a target actor built from a real A-pose photo, the
# dancer's motion carried onto it and drawn in his place; writes out/demo.mp4 (source | result)
# and prints the latency summary.
demo: build
	@mkdir -p out
	build/release/bin/doppel build-target --input $(DEMO_TARGET) --out out/demo-target.doppel
	build/release/bin/doppel run --input $(DEMO_INPUT) --target out/demo-target.doppel --layout side-by-side \
	  --output out/demo.mp4 --stats-json out/demo-stats.json --trace out/demo-trace.json
	@echo "wrote out/demo.mp4 (target: out/demo-target.doppel, stats: out/demo-stats.json, trace: out/demo-trace.json)"

test: build
	ctest --preset release -j $(JOBS) --no-tests=error

bench: build
	@mkdir -p out
	scripts/bench.sh build/release out/bench

# The paper's protocol on the synthetic paired benchmark (configs/synth.toml: four actors, four
# motions): every ordered pair and motion through the whole pipeline, for the method and its three
# ablations; tables in out/bench-paper/report/paper.md (and .json).
bench-paper: build
	@mkdir -p out/bench-paper
	build/release/bin/doppel synth --out out/bench-paper/data
	build/release/bin/doppel bench-paper --data out/bench-paper/data --report out/bench-paper/report

# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer: the `unit` and `integration`
# tiers and the `e2e` tests labelled `sanitize` (the asan presets choose them by label; README,
# "Testing").
asan: setup
	@cmake --preset asan >/dev/null
	@cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS) --no-tests=error

# The tests labelled `threaded` (the pipeline's threads) under ThreadSanitizer.
tsan: setup
	@cmake --preset tsan >/dev/null
	@cmake --build --preset tsan -j $(JOBS)
	ctest --preset tsan -j $(JOBS) --no-tests=error

# libFuzzer on every fuzz target for FUZZ_SECONDS each (clang).
FUZZ_SECONDS ?= 60
fuzz: setup
	@cmake --preset fuzz >/dev/null
	@cmake --build --preset fuzz -j $(JOBS)
	scripts/fuzz.sh build/fuzz $(FUZZ_SECONDS)

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf build out
