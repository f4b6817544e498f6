# The two commands of the quick start. Each installs missing Debian packages
# (scripts/install-deps), configures, builds into build/ and runs.
BUILD ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test bench sanitize clean format install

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

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

bench: build
	./$(BUILD)/strand_bench --out out/bench

# Libraries, headers, CMake package, pkg-config files, the tool and the docs
# (docs/embedding.md).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# ASan + UBSan build and test run, in its own build tree.
sanitize:
	$(MAKE) test BUILD=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_FLAGS="-DSTRAND_SANITIZE=ON"

format:
	find engine host bench tests -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) build-asan out
