# stoft: top-level entry points (see README.md).
# deps  : install every Debian package the project needs (idempotent, root or sudo).
# build : configure + build Release into build/, binaries in build/bin/.
# test  : deps + build + the whole ctest suite.
# run   : deps + build + the accuracy sweep on its defaults into $(SWEEP_DIR), then prints
#         where the report is.
# sanitize: AddressSanitizer + UBSan build (RelWithDebInfo at -O1 with line tables, as the
#         sanitizers advise, and cheaper to compile than -O2 -g) in $(SANITIZE_DIR), then the
#         whole ctest suite on it; any sanitizer report fails the test that caused it and the
#         target. Slow, so it is not part of CI's `make test`: on the 2-core build machine, shared
#         (load 6-8) and with few ccache hits, the instrumented build takes about 70 minutes and
#         the suite (651 tests, -j2, timeouts scaled by 5) 5 to 7 minutes.

BUILD_DIR ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Inside the build tree: generated, ignored by git, removed by `make clean`, and never mixed
# up with the committed copy in reports/accuracy-sweep/ (regenerated on purpose, with its
# command).
SWEEP_DIR ?= $(BUILD_DIR)/sweep
SANITIZE_DIR ?= build-sanitize

APT_PACKAGES := build-essential cmake pkg-config \
  libeigen3-dev libnlopt-cxx-dev libceres-dev coinor-libipopt-dev \
  libmujoco-dev libqhull-dev liburdfdom-dev \
  libgtest-dev libbenchmark-dev libgoogle-glog-dev \
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev \
  libegl-dev libegl-mesa0 libgl1-mesa-dri ffmpeg parallel \
  libopencv-dev

SUDO := $(shell [ "$$(id -u)" = "0" ] || echo sudo)

.PHONY: deps build test run bench clean sanitize

deps:
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "make deps: all packages present"; fi

build:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: deps build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

run: deps build
	$(BUILD_DIR)/bin/stoft sweep --out $(SWEEP_DIR)
	@echo "make run: report in $(SWEEP_DIR)/report.md (beside it: summary.json, success-rate.svg, trials.csv)"

# detect_leaks=0: MuJoCo, EGL and Ipopt keep process-lifetime allocations that LeakSanitizer
# reports at exit; the address and undefined-behaviour checks stay on and fatal. Every report
# (of a test or of a program a test runs) is also written under $(SANITIZE_LOGS), and any file
# there fails the target, so a child's report cannot hide behind a test that expects an error.
SANITIZE_LOGS = $(abspath $(SANITIZE_DIR))/sanitizer-reports
sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTOFT_SANITIZE=ON \
	  -DSTOFT_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
	  -DSTOFT_TEST_TIMEOUT_SCALE=5
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	rm -rf $(SANITIZE_LOGS) && mkdir -p $(SANITIZE_LOGS)
	cd $(SANITIZE_DIR) && \
	  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:detect_stack_use_after_return=0:log_path=$(SANITIZE_LOGS)/asan \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:log_path=$(SANITIZE_LOGS)/ubsan \
	  ctest --output-on-failure -j $(JOBS) --timeout 3000
	@if [ -n "$$(ls -A $(SANITIZE_LOGS))" ]; then \
	  echo "make sanitize: sanitizer reports in $(SANITIZE_LOGS):"; head -n 40 $(SANITIZE_LOGS)/*; exit 1; \
	else echo "make sanitize: no sanitizer report"; fi

bench: build
	$(BUILD_DIR)/bin/stoft bench plan

clean:
	rm -rf $(BUILD_DIR)
