# The two commands: `make demo` and `make test`. Both install what is missing
# (ci/install-deps), configure and build; see README.md.
BUILD_DIR ?= build
export BUILD_DIR

.PHONY: all deps build test demo bench verify-matrix clean

all: build

deps:
	ci/install-deps

build: deps
	ci/build

test: deps
	ci/test

demo: build
	ci/demo

bench: build
	ci/bench

verify-matrix: build
	ci/verify-matrix

clean:
	rm -rf $(BUILD_DIR)
