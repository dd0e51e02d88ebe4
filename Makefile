# The two commands: `make run` (the built-in default scene) and `make test` (the whole suite,
# then again under AddressSanitizer + UndefinedBehaviorSanitizer, then each fuzz target for
# FUZZ_SECONDS). Both install what is missing and configure and build first.
JOBS  ?= $(shell nproc)
BUILD ?= build
ASAN  ?= build-asan
FUZZ  ?= build-fuzz
# Seconds per fuzz target (fuzz/: the scene loader with overrides, the OBJ reader, run.toml;
# scripts/fuzz-sweep.py: the sweep file reader).
FUZZ_SECONDS ?= 45

.PHONY: all deps deps-test build run test test-release test-sanitize test-fuzz fuzz fuzz-build bench format \
        format-check clean

all: build

deps:
	@scripts/install-deps.sh

# What the suite needs beyond the build (real clients such as Blender, Python's test tools).
deps-test:
	@scripts/install-deps.sh --test

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

run: build
	$(BUILD)/drape run --out out/drape --force

test: test-release test-sanitize test-fuzz

# The test packages first, so that cmake finds them (tinygltf) when it configures.
test-release: deps-test build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-sanitize: deps
	cmake -S . -B $(ASAN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDRAPE_SANITIZE=ON -DDRAPE_BUILD_BENCH=OFF
	cmake --build $(ASAN) -j $(JOBS)
	cd $(ASAN) && ctest --output-on-failure -j $(JOBS)

# libFuzzer needs clang: a build of the library and the fuzz targets only, in its own folder.
fuzz-build: deps
	cmake -S . -B $(FUZZ) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DDRAPE_FUZZ=ON -DDRAPE_BUILD_TESTS=OFF -DDRAPE_BUILD_BENCH=OFF
	cmake --build $(FUZZ) -j $(JOBS) --target drape_fuzzers

# Each target for FUZZ_SECONDS on a scratch copy of fuzz/corpus/TARGET; fails on a crash,
# a sanitizer report, a leak or a hang (scripts/fuzz.sh).
fuzz: fuzz-build
	scripts/fuzz.sh $(FUZZ) $(FUZZ_SECONDS)

test-fuzz: fuzz

bench: build
	$(BUILD)/drape bench --grid 70
	$(BUILD)/drape bench --grid 256 --frames 5
	$(BUILD)/bench/drape_bench --benchmark_min_time=1

format:
	clang-format -i $$(git ls-files '*.cpp' '*.h')

format-check:
	clang-format --dry-run -Werror $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD) $(ASAN) $(FUZZ)
