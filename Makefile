# Quick start on Debian 12:  make demo  (deps, build, bake the built-in sky into out/)
#                            make test  (deps, build, the whole ctest suite)
BUILD ?= build
ASAN_BUILD ?= build-asan
VALGRIND_BUILD ?= build-valgrind
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 30
JOBS ?= 2

.PHONY: all deps build demo test test-sanitize test-valgrind fuzz bench clean

all: build

deps:
	@./scripts/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

tests/js/node_modules: tests/js/package.json tests/js/package-lock.json
	cd tests/js && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --no-audit --no-fund --silent
	@touch $@

demo: build
	$(BUILD)/splitsum bake -o out
	@echo "demo: wrote out/ (see out/manifest.json)"

test: build tests/js/node_modules
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The same suite under AddressSanitizer + UndefinedBehaviorSanitizer.
test-sanitize: deps tests/js/node_modules
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DSPLITSUM_SANITIZE=ON -DSPLITSUM_BENCH=OFF \
	  -DCMAKE_C_FLAGS=-O1
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  SS_SANITIZED=1 ctest --output-on-failure -j $(JOBS)

# libFuzzer (clang, ASan + UBSan): every reader, ss_load_environment and the CLI argument
# parser, FUZZ_SECONDS each (default 30). A crash fails the target; see docs/robustness.md.
fuzz: deps
	FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_BUILD=$(FUZZ_BUILD) FUZZ_JOBS=$(JOBS) ./scripts/fuzz.sh

# The ctest suite once under valgrind memcheck (Debug build): any error or definite/indirect
# leak fails the test (exit 99: the CLI itself exits 1 on bad input, which tests expect). Programs
# that run the CLI are traced into it; system tools (bash, node) are not. SS_SANITIZED=1 and
# SS_VALGRIND=1 shrink the heavier tests. test_install (cmake and cc building a consumer) is
# left out: memcheck would trace bash itself, which leaks when a script exits early; so are the
# scripts that skip themselves under SS_VALGRIND at once (Vulkan's driver, Python, Chromium are
# not ours to check: test_gpu_cli, test_gpu_validation, test_python, test_engines).
VALGRIND_OPTS = --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect \
  --show-leak-kinds=definite,indirect --track-origins=no --trace-children=yes \
  --trace-children-skip=/usr/*,/bin/*,/sbin/* --quiet
test-valgrind: deps tests/js/node_modules
	cmake -S . -B $(VALGRIND_BUILD) -DCMAKE_BUILD_TYPE=Debug -DSPLITSUM_BENCH=OFF -DCMAKE_C_FLAGS=-O1
	cmake --build $(VALGRIND_BUILD) -j $(JOBS)
	cd $(VALGRIND_BUILD) && SS_SANITIZED=1 SS_VALGRIND=1 ctest -T memcheck -E "^(test_install|test_gpu_cli|test_gpu_validation|test_python|test_engines)$$" -j $(JOBS) --output-on-failure \
	  --overwrite MemoryCheckCommand=$$(command -v valgrind) \
	  --overwrite "MemoryCheckCommandOptions=$(VALGRIND_OPTS)"

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(VALGRIND_BUILD) $(FUZZ_BUILD) out
