# The two commands of the quick start. Each installs missing Debian packages
# (scripts/install-deps), configures, builds into build/ and runs.
BUILD ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test bench sanitize tsan fuzz-build fuzz-short fuzz clean format install

all: build

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j$(JOBS)

# strand demo writes out/demo/ (pictures, videos, report.json); the report
# page is drawn from report.json even when a backend failed its validation,
# and make demo then ends with strand demo's exit code.
demo: build
	./$(BUILD)/strand demo --out out/demo; rc=$$?; \
	  /usr/bin/python3 scripts/demo-report out/demo && exit $$rc

# The suite, then (FUZZ=1, the default) the fuzzers' short runs (make
# fuzz-short below; docs/reliability.md, "Fuzzing"). make sanitize and make
# tsan are not in it yet: see "Sanitizers" there.
FUZZ ?= 1
test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
ifeq ($(FUZZ),1)
	$(MAKE) fuzz-short
endif

bench: build
	./$(BUILD)/strand_bench --out out/bench

# Libraries, headers, CMake package, pkg-config files, the tool and the docs
# (docs/embedding.md).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# ASan + UBSan (clang, -O1) and ThreadSanitizer (gcc, -O1), each in its own
# tree: the engine and the test binaries that need only the engine, plus
# the C API test (tests/sanitizers). The host's readers are covered by the
# fuzzers instead; the scope keeps CI under 30 minutes on 2 cores
# (docs/reliability.md, "Sanitizers").
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
SANITIZER_FLAGS = -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DSTRAND_BUILD_BENCH=OFF
sanitize: deps
	CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) $(SANITIZER_FLAGS) -DSTRAND_SANITIZE=ON $(CMAKE_FLAGS)
	cmake --build $(ASAN_BUILD) -j$(JOBS) --target strand_sanitized_tests
	cd $(ASAN_BUILD) && ctest --output-on-failure -j$(JOBS) -L sanitized
tsan: deps
	cmake -S . -B $(TSAN_BUILD) $(SANITIZER_FLAGS) -DSTRAND_SANITIZE_THREAD=ON $(CMAKE_FLAGS)
	cmake --build $(TSAN_BUILD) -j$(JOBS) --target strand_sanitized_tests
	cd $(TSAN_BUILD) && ctest --output-on-failure -j$(JOBS) -L sanitized

# libFuzzer targets (tests/fuzz, a clang project of its own in build-fuzz):
# fuzz-short runs each for FUZZ_TEST_SECONDS (make test), make fuzz for
# FUZZ_SECONDS; new inputs and crashes go under build-fuzz/work.
FUZZ_BUILD ?= build-fuzz
FUZZ_TEST_SECONDS ?= 10
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= $(patsubst tests/fuzz/fuzz_%.cpp,%,$(wildcard tests/fuzz/fuzz_*.cpp))
fuzz-build: deps
	cmake -S tests/fuzz -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
	  -DSTRAND_FUZZ_TEST_SECONDS=$(FUZZ_TEST_SECONDS) $(CMAKE_FLAGS)
	cmake --build $(FUZZ_BUILD) -j$(JOBS)
fuzz-short: fuzz-build
	cd $(FUZZ_BUILD) && ctest --output-on-failure -L fuzz
fuzz: fuzz-build
	@for t in $(FUZZ_TARGETS); do echo "== fuzz_$$t, $(FUZZ_SECONDS) s"; \
	  tests/fuzz/run-fuzzer $(FUZZ_BUILD)/fuzz_$$t $(FUZZ_SECONDS) $(FUZZ_BUILD)/work || exit 1; done

format:
	find engine host bench tests -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD) $(FUZZ_BUILD) out
