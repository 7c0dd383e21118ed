# The two set-up commands (see README):  make demo   and   make test
BUILD ?= build
JOBS ?= $(shell nproc)
LOTUS := $(BUILD)/apps/lotus

.PHONY: demo test build configure bootstrap bootstrap-test format-check bench clean

demo: bootstrap build
	$(LOTUS) run --preset demo --suite tabletop-goal --algo lotus --seed 1 --out runs/demo --resume

test: bootstrap-test format-check build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bootstrap:
	scripts/bootstrap

bootstrap-test:
	scripts/bootstrap --test

# Every C++ file formatted by .clang-format (scripts/check-format --fix formats them).
format-check:
	scripts/check-format

configure:
	@test -f $(BUILD)/CMakeCache.txt || cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

bench: build
	cmake --build $(BUILD) -j $(JOBS) --target lotus_bench

clean:
	rm -rf $(BUILD)
