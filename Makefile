# sphdem build.  `make` builds build/sphdem; see README.md for the rest.
#   make test        all unit and case-level tests (installs missing packages)
#   make SAN=1 test  the same under AddressSanitizer + UBSan (build-san/)
#   make fuzz        the case, STL and checkpoint readers fuzzed (clang's libFuzzer, ASan,
#                    UBSan; FUZZ_SECONDS each, default 60; build-fuzz/)
#   make bench       benchmarks, figures into docs/benchmarks.md
#   make demo        the default case, output in out/demo
#   make validate    validation runs and ParaView checks, docs/validation.md
#   make accuracy    the shipped cases against their benchmarks, docs/accuracy.md
#   make report      speed against error, docs/speed-vs-error.md (QUICK=1: minutes)
#   make stress      the hard cases (studies/stress.json), docs/stability.md
#   PORTABLE=1       no -march=native

CC      ?= gcc
PKGS    := hdf5 libcjson gsl
PY      := /usr/bin/python3

# FUZZ first: make SAN=1 test passes SAN=1 on to the fuzz build it makes
ifeq ($(FUZZ),1)
# libFuzzer's coverage in every object, ASan + UBSan (make fuzz)
CC      := clang
BUILD   := build-fuzz
OPT     := -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined \
           -fno-sanitize-recover=undefined -Wno-unknown-warning-option
LDSAN   := -fsanitize=address,undefined
else ifeq ($(SAN),1)
BUILD   := build-san
OPT     := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
LDSAN   := -fsanitize=address,undefined
else
BUILD   := build
OPT     := -O3 -g $(if $(PORTABLE),,-march=native)
LDSAN   :=
endif

# snprintf truncation is intended where buffers are bounded: no warning for it.
# -fno-math-errno: no code reads errno after a libm call, and with errno
# sqrt() is a branch that keeps the SPH pair loops from vectorising.
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null)
CFLAGS  += -std=c11 -D_GNU_SOURCE $(OPT) -fopenmp -Wall -Wextra -Werror \
           -Wno-unknown-pragmas -Wno-format-truncation -fno-math-errno -fPIC -Icore $(PKG_CFLAGS)
LDLIBS  := $(PKG_LIBS) -ldl -lm
LDFLAGS += -fopenmp $(LDSAN)

CORE_SRC   := $(filter-out core/main.c,$(wildcard core/*.c))
PLUGIN_SRC := $(wildcard plugins/*/*.c)
LIB_OBJ    := $(patsubst %.c,$(BUILD)/obj/%.o,$(CORE_SRC) $(PLUGIN_SRC)) \
              $(BUILD)/obj/stage_list.o
UNIT_SRC   := $(wildcard tests/unit/test_*.c)
UNIT_BIN   := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC))

.PHONY: all deps deps-validate test fuzz bench demo validate docs accuracy report stress format tidy clean
all: $(BUILD)/sphdem

$(BUILD)/obj/%.o: %.c $(wildcard core/*.h plugins/*/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

# The built-in stage list: every `const sd_stage sd_stage_*` and
# `const sd_integrator sd_integrator_*` defined in plugins/ (FFmpeg's
# allfilters pattern: no constructors, a list made at build time).
$(BUILD)/stage_list.c: $(PLUGIN_SRC) tools/gen_stage_list.sh
	@mkdir -p $(dir $@)
	sh tools/gen_stage_list.sh $(PLUGIN_SRC) > $@
$(BUILD)/obj/stage_list.o: $(BUILD)/stage_list.c core/stage.h
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libsphdem.a: $(LIB_OBJ)
	ar rcs $@ $^

# -rdynamic: plugins loaded with dlopen call the core's functions.
$(BUILD)/sphdem: $(BUILD)/obj/core/main.o $(BUILD)/libsphdem.a
	$(CC) $(LDFLAGS) -rdynamic $^ $(LDLIBS) -o $@

$(BUILD)/tests/%: tests/unit/%.c $(BUILD)/libsphdem.a tests/unit/test_util.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -Itests/unit $< $(BUILD)/libsphdem.a $(LDFLAGS) -rdynamic $(LDLIBS) -lcmocka -o $@

# A user plugin, built as a user would: a shared object with sd_plugin.
$(BUILD)/tests/libsdtest.so: tests/plugin/test_plugin.c core/*.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -shared $< -o $@

$(BUILD)/bench_neighbours: tools/bench/bench_neighbours.c $(BUILD)/libsphdem.a
	$(CC) $(CFLAGS) $< $(BUILD)/libsphdem.a $(LDFLAGS) $(LDLIBS) -o $@

deps:
	@sh tools/install_deps.sh

deps-validate:
	@sh tools/install_deps.sh --validate

test: deps
	$(MAKE) $(BUILD)/sphdem $(UNIT_BIN) $(BUILD)/tests/libsdtest.so
	BUILD=$(BUILD) PY=$(PY) sh tests/run_tests.sh

# The fuzz targets (tests/fuzz/*.c), linked with libFuzzer's main.
FUZZ_TARGETS := case stl checkpoint
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_file.h $(BUILD)/libsphdem.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -fsanitize=fuzzer $< $(BUILD)/libsphdem.a $(LDFLAGS) $(LDLIBS) -o $@

FUZZ_SECONDS ?= 60
fuzz: deps
	$(MAKE) FUZZ=1 $(patsubst %,build-fuzz/fuzz/fuzz_%,$(FUZZ_TARGETS))
	BUILD=build-fuzz FUZZ_SECONDS=$(FUZZ_SECONDS) sh tests/fuzz/run.sh $(FUZZ_TARGETS)

bench: deps
	$(MAKE) $(BUILD)/sphdem $(BUILD)/bench_neighbours
	BUILD=$(BUILD) sh tools/bench.sh

# The default case: the paper's dam break with a column of three cubes, at a
# resolution that finishes in minutes on 2 cores (DEMO_DP; the case's own
# dp = 0.02 m takes over an hour).
DEMO_DP ?= 0.05
demo: deps
	$(MAKE) $(BUILD)/sphdem
	$(BUILD)/sphdem run cases/canelas3.json --set dp=$(DEMO_DP) --out out/demo --overwrite
	$(PY) tools/plot_bodies.py out/demo out/demo/cubes.png --x0 3.5 --title "canelas3, dp = $(DEMO_DP) m"
	$(PY) tools/quicklook.py out/demo --every 2
	@echo "A look: out/demo/quicklook.png (the last frame; all in out/demo/quicklook/, an MP4 where ffmpeg is);"
	@echo "ParaView: out/demo/particles.xdmf (fluid, walls) and out/demo/particles_bodies.xdmf (cubes);"
	@echo "cubes' x(t), z(t) and tilt: out/demo/cubes.png; bodies.csv, summary.json beside them"

validate: deps deps-validate
	$(MAKE) $(BUILD)/sphdem
	BUILD=$(BUILD) PY=$(PY) sh tools/validate.sh

# docs/stability.md: every case of the stress suite run (about 30 min on 2
# cores) and held to its bounds; fails if one misses them
stress: deps
	$(MAKE) $(BUILD)/sphdem
	SPHDEM=$(BUILD)/sphdem $(PY) tools/stress.py studies/stress.json --threads $${THREADS:-2}

docs: $(BUILD)/sphdem
	$(BUILD)/sphdem plugins --markdown > docs/options.md
	$(PY) tools/cases_table.py $(BUILD)/sphdem README.md

# docs/speed-vs-error.md from studies/report.json: archived runs, and the
# runs it makes itself (QUICK=1: only those under 1e8 particle-steps)
report: deps
	$(MAKE) $(BUILD)/sphdem
	SPHDEM=$(BUILD)/sphdem $(PY) tools/report.py studies/report.json $(if $(QUICK),--quick)

# docs/accuracy.md from studies/accuracy.json: runs what the archive lacks
# (hours for the canelas cases at dp 0.02 m); REPORT=1 runs nothing
accuracy: deps
	$(MAKE) $(BUILD)/sphdem
	SPHDEM=$(BUILD)/sphdem $(PY) tools/accuracy.py studies/accuracy.json $(if $(REPORT),--report)

format:
	clang-format -i core/*.[ch] plugins/*/*.[ch] tests/unit/*.[ch] tests/plugin/*.c tests/fuzz/*.[ch] tools/bench/*.c

# clang-tidy (checks in .clang-tidy) with the flags clang knows: no gcc-only
# warnings, no -march.
TIDY_FLAGS = $(filter-out -Werror -Wno-format-truncation -march=native $(OPT),$(CFLAGS))
tidy:
	clang-tidy -quiet core/*.c plugins/*/*.c tests/fuzz/*.c -- $(TIDY_FLAGS) -I$(BUILD)

clean:
	rm -rf build build-san
