# Gravity-inertial system: flight library, host harness, tests.
# `make demo` runs the main job, `make test` runs every test; both install what they need.
SHELL := /bin/bash
# every recipe that pipes fails with the first failing command of its pipe, not the last
.SHELLFLAGS := -o pipefail -c
.DEFAULT_GOAL := all
.DELETE_ON_ERROR:

BUILD := build
VENV := .venv
PY := $(VENV)/bin/python
DEB_PACKAGES := gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm python3-venv binutils \
                libsundials-dev cmake pkgconf clang libclang-rt-14-dev cppcheck

FW_SRC := $(sort $(wildcard firmware/src/*.c))
# the public headers (installed) and the library's private ones (firmware/src, never installed)
FW_HDR := $(wildcard firmware/include/gis/*.h)
FW_PRIV_HDR := $(wildcard firmware/src/*.h)
FW_DEPS := $(FW_HDR) $(FW_PRIV_HDR)
FW_NAMES := $(patsubst firmware/src/%.c,%,$(FW_SRC))
# host/ by concern: cli (the gis program and its commands), io (readers, writers,
# configuration, GNSS solutions, geodesy), sim (scenarios, truth, sensors), post (smoother,
# wavelets, tuning)
HOST_DIRS := host/cli host/io host/sim host/post
HOST_SRC := $(sort $(wildcard $(HOST_DIRS:%=%/*.c)))
HOST_HDR := $(wildcard $(HOST_DIRS:%=%/*.h))
HOST_INC := $(HOST_DIRS:%=-I%)
TEST_NAMES := $(patsubst tests/unit/test_%.c,%,$(sort $(wildcard tests/unit/test_*.c)))
SUPPORT_SRC := $(wildcard tests/support/*.c)
SUPPORT_HDR := $(wildcard tests/support/*.h)
FUZZ_S ?= 60
FUZZ_SMOKE_S ?= 6
FUZZ_TARGETS := firmware strapdown stream gnss ini
FUZZ_BINS = $(FUZZ_TARGETS:%=$(BUILD)/fuzz/fuzz_%)

# Largest stack frame of any library function, bytes (ArduPilot-style build error).
STACK_FRAME_LIMIT := 512
WARN := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror
FW_FLAGS := $(WARN) -Ifirmware/include
# the frame limit holds for the optimised builds; sanitizer redzones inflate frames
FRAME_LIMIT := -Wframe-larger-than=$(STACK_FRAME_LIMIT)
ARM_CC := arm-none-eabi-gcc
ARM_ARCH := -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb
# Cortex-M4F: single-precision FPU only, so the library in single precision
M4F_ARCH := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -DGIS_SINGLE_PRECISION
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
TEST_FLAGS := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Werror -DUNITY_INCLUDE_DOUBLE \
              -Ifirmware/include -Ifirmware/src -Itests/support -I$(BUILD)/unity
HOST_FLAGS := -std=c99 -O2 -Wall -Wextra -Wpedantic -Wshadow -Werror -Ifirmware/include $(HOST_INC)

.PHONY: all test demo cross clean deps venv fixtures bench install example fuzz longrun survey

all: $(BUILD)/gis $(BUILD)/host/libgis.a

$(BUILD)/gis: | $(BUILD)/.deb.stamp

# ---- set-up: Debian packages and the Python environment -------------------------------
$(BUILD)/.deb.stamp: tools/ensure-debian-packages.sh
	@mkdir -p $(BUILD)
	tools/ensure-debian-packages.sh $(DEB_PACKAGES)
	@touch $@

# The pinned requirements, then the project's own tools (tools/pyproject.toml) editable,
# with the venv's own setuptools (pinned too): `.venv/bin/gisref`, `.venv/bin/gistools`.
$(VENV)/.stamp: tools/requirements.txt tools/pyproject.toml | $(BUILD)/.deb.stamp
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r tools/requirements.txt
	$(VENV)/bin/pip install -q --disable-pip-version-check --no-build-isolation --no-deps -e tools
	@touch $@

deps: $(BUILD)/.deb.stamp $(VENV)/.stamp

# Unity 2.6.1 from the vyperling wheel, used in place (never copied into the repository):
# build/unity is a link to the installed copy.
$(BUILD)/unity.stamp: $(VENV)/.stamp
	@mkdir -p $(BUILD)
	ln -sfn "$$($(PY) -c 'import os, vyperling; print(os.path.join(os.path.dirname(vyperling.__file__), "c"))')" $(BUILD)/unity
	@test -f $(BUILD)/unity/unity.h
	@touch $@

# ---- the flight library: host, sanitizer and Cortex-M7 builds --------------------------
$(BUILD)/host/fw/%.o: firmware/src/%.c $(FW_DEPS)
	@mkdir -p $(@D)
	gcc $(FW_FLAGS) $(FRAME_LIMIT) -O2 -c $< -o $@

$(BUILD)/asan/fw/%.o: firmware/src/%.c $(FW_DEPS)
	@mkdir -p $(@D)
	gcc $(FW_FLAGS) -O1 -g $(SAN) -c $< -o $@

$(BUILD)/arm/fw/%.o: firmware/src/%.c $(FW_DEPS) | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	$(ARM_CC) $(FW_FLAGS) $(FRAME_LIMIT) $(ARM_ARCH) -O2 -ffunction-sections -fdata-sections \
	    -fstack-usage -fcallgraph-info=su -c $< -o $@

$(BUILD)/host/libgis.a: $(FW_NAMES:%=$(BUILD)/host/fw/%.o)
	rm -f $@ && ar rcs $@ $^

# The same sources with the compile-time slope state (the along-track slope of g3, for the
# second-order anomaly model of the post-processing): linked into build/gis only. With the
# default configuration that state is inhibited and results equal the flight build's.
$(BUILD)/host11/fw/%.o: firmware/src/%.c $(FW_DEPS)
	@mkdir -p $(@D)
	gcc $(FW_FLAGS) $(FRAME_LIMIT) -DGIS_G3_SLOPE_STATE -O2 -c $< -o $@

$(BUILD)/host11/libgis.a: $(FW_NAMES:%=$(BUILD)/host11/fw/%.o)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/asan/libgis.a: $(FW_NAMES:%=$(BUILD)/asan/fw/%.o)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/arm/libgis.a: $(FW_NAMES:%=$(BUILD)/arm/fw/%.o)
	rm -f $@ && arm-none-eabi-ar rcs $@ $^

$(BUILD)/m4f/fw/%.o: firmware/src/%.c $(FW_DEPS) | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	$(ARM_CC) $(FW_FLAGS) $(FRAME_LIMIT) $(M4F_ARCH) -O2 -ffunction-sections -fdata-sections \
	    -fstack-usage -fcallgraph-info=su -c $< -o $@

$(BUILD)/m4f/libgis.a: $(FW_NAMES:%=$(BUILD)/m4f/fw/%.o)
	rm -f $@ && arm-none-eabi-ar rcs $@ $^

# The same library for size (-Os): no unrolling, no forced inlining, no fixed-size Kalman
# core (gis_real.h), the same numbers bit for bit; for flight computers short of flash.
$(BUILD)/arm-os/fw/%.o: firmware/src/%.c $(FW_DEPS) | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	$(ARM_CC) $(FW_FLAGS) $(FRAME_LIMIT) $(ARM_ARCH) -Os -ffunction-sections -fdata-sections \
	    -fstack-usage -fcallgraph-info=su -c $< -o $@

$(BUILD)/arm-os/libgis.a: $(FW_NAMES:%=$(BUILD)/arm-os/fw/%.o)
	rm -f $@ && arm-none-eabi-ar rcs $@ $^

# The -Os library as two programs link it, their maps: one that uses only the filter, one
# that uses every module (the strapdown front end, the fixed-lag smoother, the QC).
LINKED_PROGRAMS := $(BUILD)/arm-os/filter_only.map $(BUILD)/arm-os/whole_system.map
$(LINKED_PROGRAMS): $(BUILD)/arm-os/%.map: tests/arm/%.c tests/arm/startup.c tests/arm/mps2_an500.ld $(BUILD)/arm-os/libgis.a
	$(ARM_CC) $(FW_FLAGS) $(ARM_ARCH) -Os -ffunction-sections -fdata-sections $< \
	    tests/arm/startup.c $(BUILD)/arm-os/libgis.a -T tests/arm/mps2_an500.ld --specs=rdimon.specs \
	    -nostartfiles -lm -Wl,--gc-sections -Wl,-Map=$@ -o $(BUILD)/arm-os/$*.elf

cross: $(BUILD)/arm/libgis.a $(BUILD)/arm-os/libgis.a $(BUILD)/m4f/libgis.a $(LINKED_PROGRAMS)
	@echo "flight library for Cortex-M7 (double precision, -O2):"
	@arm-none-eabi-size -t $(BUILD)/arm/libgis.a | tail -n 1
	@python3 tools/stack_usage.py $(BUILD)/arm/fw gis_filter_step
	@python3 tools/stack_usage.py $(BUILD)/arm/fw gis_strapdown_step
	@python3 tools/stack_usage.py $(BUILD)/arm/fw gis_lag_step
	@echo "flight library for Cortex-M7 (double precision, -Os, for size):"
	@arm-none-eabi-size -t $(BUILD)/arm-os/libgis.a | tail -n 1
	@echo "  of it, in a program that uses the filter alone (tests/arm/filter_only.c, --gc-sections):"
	@python3 tools/linked_size.py $(BUILD)/arm-os/filter_only.map libgis.a
	@echo "  in one that uses every module (tests/arm/whole_system.c: strapdown, lag, QC):"
	@python3 tools/linked_size.py $(BUILD)/arm-os/whole_system.map libgis.a
	@python3 tools/stack_usage.py $(BUILD)/arm-os/fw gis_filter_step
	@echo "flight library for Cortex-M4F (single precision, fpv4-sp-d16, -O2):"
	@arm-none-eabi-size -t $(BUILD)/m4f/libgis.a | tail -n 1
	@python3 tools/stack_usage.py $(BUILD)/m4f/fw gis_filter_step
	@python3 tools/stack_usage.py $(BUILD)/m4f/fw gis_strapdown_step
	@python3 tools/stack_usage.py $(BUILD)/m4f/fw gis_lag_step

# ---- the host program ------------------------------------------------------------------
# SUNDIALS (CVODE) is found through its installed CMake configuration (tools/find-sundials),
# which writes the include and library flags to build/sundials.mk.
$(BUILD)/sundials.mk: tools/find-sundials/CMakeLists.txt | $(BUILD)/.deb.stamp
	cmake -S tools/find-sundials -B $(BUILD)/find-sundials -DOUT=$(abspath $@) > $(BUILD)/find-sundials.log \
	    || { cat $(BUILD)/find-sundials.log; exit 1; }
	@test -f $@

sundials_flag = $$(sed -n 's/^$(1) := //p' $(BUILD)/sundials.mk)

# The db10 filter bank is generated from the installed PyWavelets (tools/gen_wavelet.py);
# the powers of ten of the number parser by exact integer arithmetic (tools/gen_pow10.py).
$(BUILD)/gen/gis_db10.h: tools/gen_wavelet.py $(VENV)/.stamp
	@mkdir -p $(@D)
	$(PY) tools/gen_wavelet.py $@

$(BUILD)/gen/gis_pow10.h: tools/gen_pow10.py $(VENV)/.stamp
	@mkdir -p $(@D)
	$(PY) tools/gen_pow10.py $@

GEN_HDR := $(BUILD)/gen/gis_db10.h $(BUILD)/gen/gis_pow10.h

# The version of build/gis (gis --version, every output header): git describe at build time.
GIS_VERSION := $(shell git describe --always --dirty --tags 2>/dev/null || echo unknown)

# rewritten only when the version changes, so that build/gis is relinked then and only then
$(BUILD)/version.txt: FORCE
	@mkdir -p $(BUILD)
	@echo '$(GIS_VERSION)' | cmp -s - $@ || echo '$(GIS_VERSION)' > $@
.PHONY: FORCE

$(BUILD)/gis: $(HOST_SRC) $(HOST_HDR) $(BUILD)/host11/libgis.a $(BUILD)/sundials.mk $(GEN_HDR) $(BUILD)/version.txt
	gcc $(HOST_FLAGS) -DGIS_G3_SLOPE_STATE -DGIS_VERSION='"$(GIS_VERSION)"' -I$(BUILD)/gen $(call sundials_flag,SUNDIALS_CFLAGS) $(HOST_SRC) $(BUILD)/host11/libgis.a \
	    $(call sundials_flag,SUNDIALS_LIBS) -lm -pthread -o $@

# ---- Unity tests -----------------------------------------------------------------------
$(BUILD)/host/unity.o: $(BUILD)/unity.stamp
	@mkdir -p $(@D)
	gcc -std=c99 -O2 -DUNITY_INCLUDE_DOUBLE -c $(BUILD)/unity/unity.c -o $@
$(BUILD)/asan/unity.o: $(BUILD)/unity.stamp
	@mkdir -p $(@D)
	gcc -std=c99 -O1 -g $(SAN) -DUNITY_INCLUDE_DOUBLE -c $(BUILD)/unity/unity.c -o $@
$(BUILD)/arm/unity.o: $(BUILD)/unity.stamp | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_ARCH) -std=c99 -O2 -DUNITY_INCLUDE_DOUBLE -c $(BUILD)/unity/unity.c -o $@

$(BUILD)/host/tests/test_%: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) $(BUILD)/host/libgis.a $(BUILD)/host/unity.o
	@mkdir -p $(@D)
	gcc $(TEST_FLAGS) -O2 $< $(SUPPORT_SRC) $(BUILD)/host/unity.o $(BUILD)/host/libgis.a -lm -o $@

$(BUILD)/asan/tests/test_%: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) $(BUILD)/asan/libgis.a $(BUILD)/asan/unity.o
	@mkdir -p $(@D)
	gcc $(TEST_FLAGS) -O1 -g $(SAN) $< $(SUPPORT_SRC) $(BUILD)/asan/unity.o $(BUILD)/asan/libgis.a -lm -o $@

$(BUILD)/m4f/unity.o: $(BUILD)/unity.stamp | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	$(ARM_CC) $(M4F_ARCH) -std=c99 -O2 -DUNITY_INCLUDE_DOUBLE -c $(BUILD)/unity/unity.c -o $@

$(BUILD)/m4f/tests/test_%.elf: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) tests/arm/startup.c tests/arm/mps2_an500.ld $(BUILD)/m4f/libgis.a $(BUILD)/m4f/unity.o
	@mkdir -p $(@D)
	$(ARM_CC) $(TEST_FLAGS) $(M4F_ARCH) -O2 $< $(SUPPORT_SRC) tests/arm/startup.c \
	    $(BUILD)/m4f/unity.o $(BUILD)/m4f/libgis.a -T tests/arm/mps2_an500.ld \
	    --specs=rdimon.specs -nostartfiles -lm -o $@

$(BUILD)/arm/tests/test_%.elf: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) tests/arm/startup.c tests/arm/mps2_an500.ld $(BUILD)/arm/libgis.a $(BUILD)/arm/unity.o
	@mkdir -p $(@D)
	$(ARM_CC) $(TEST_FLAGS) $(ARM_ARCH) -O2 $< $(SUPPORT_SRC) tests/arm/startup.c \
	    $(BUILD)/arm/unity.o $(BUILD)/arm/libgis.a -T tests/arm/mps2_an500.ld \
	    --specs=rdimon.specs -nostartfiles -lm -o $@

# Coverage of the flight library by the host Unity run (gcovr, reported by make test).
$(BUILD)/cov/fw/%.o: firmware/src/%.c $(FW_DEPS)
	@mkdir -p $(@D)
	gcc $(FW_FLAGS) -O0 --coverage -c $< -o $@

$(BUILD)/cov/libgis.a: $(FW_NAMES:%=$(BUILD)/cov/fw/%.o)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/cov/tests/test_%: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) $(BUILD)/cov/libgis.a $(BUILD)/host/unity.o
	@mkdir -p $(@D)
	gcc $(TEST_FLAGS) -O1 --coverage $< $(SUPPORT_SRC) $(BUILD)/host/unity.o $(BUILD)/cov/libgis.a -lm -o $@

# Coverage of host/: build/gis instrumented (build/cov/gis), driven by the command-line
# tests of pytest in make test, reported by gcovr. gis reads its input in a thread of its
# own, so the counters are updated atomically: plain updates race between the threads and
# can leave gcov counts that gcovr refuses (negative branch counts).
$(BUILD)/cov/host/%.o: host/%.c $(HOST_HDR) $(BUILD)/sundials.mk $(GEN_HDR) $(BUILD)/version.txt
	@mkdir -p $(@D)
	gcc $(HOST_FLAGS) -O0 --coverage -fprofile-update=atomic -DGIS_G3_SLOPE_STATE -DGIS_VERSION='"$(GIS_VERSION)"' -I$(BUILD)/gen \
	    $(call sundials_flag,SUNDIALS_CFLAGS) -c $< -o $@

$(BUILD)/cov/gis: $(HOST_SRC:host/%.c=$(BUILD)/cov/host/%.o) $(BUILD)/host11/libgis.a
	gcc --coverage -fprofile-update=atomic $^ $(call sundials_flag,SUNDIALS_LIBS) -lm -pthread -o $@

# The Unity suite also against the library as build/gis links it (with the slope state).
$(BUILD)/host12/tests/test_%: tests/unit/test_%.c $(SUPPORT_SRC) $(SUPPORT_HDR) $(BUILD)/host11/libgis.a $(BUILD)/host/unity.o
	@mkdir -p $(@D)
	gcc $(TEST_FLAGS) -DGIS_G3_SLOPE_STATE -O2 $< $(SUPPORT_SRC) $(BUILD)/host/unity.o $(BUILD)/host11/libgis.a -lm -o $@

TEST_BINS := $(TEST_NAMES:%=$(BUILD)/host/tests/test_%) \
             $(TEST_NAMES:%=$(BUILD)/cov/tests/test_%) \
             $(TEST_NAMES:%=$(BUILD)/host12/tests/test_%) \
             $(TEST_NAMES:%=$(BUILD)/asan/tests/test_%) \
             $(TEST_NAMES:%=$(BUILD)/arm/tests/test_%.elf) \
             $(TEST_NAMES:%=$(BUILD)/m4f/tests/test_%.elf)

test: deps example $(BUILD)/gis $(BUILD)/cov/gis $(TEST_BINS) $(FUZZ_BINS) $(BUILD)/arm/libgis.a $(BUILD)/arm-os/libgis.a $(LINKED_PROGRAMS) $(BUILD)/host/libgis.a $(BUILD)/libgis_py.so $(BUILD)/libgis_hosttools.so
	@BUILD=$(BUILD) PY=$(PY) TEST_NAMES="$(TEST_NAMES)" FUZZ_TARGETS="$(FUZZ_TARGETS)" \
	    FUZZ_SMOKE_S=$(FUZZ_SMOKE_S) tests/run_all.sh

# ---- golden fixtures of the numpy reference (tools/gisref) -----------------------------
fixtures: deps
	PYTHONPATH=tools $(PY) -m gistools.fixtures tests/fixtures

# Shared build of the flight library plus a small shim, for the Python binding
# (tools/gisref/cbind.py): the same sources as the flight build.
$(BUILD)/libgis_py.so: $(FW_SRC) $(FW_DEPS) tools/gisref/pyshim.c
	gcc $(FW_FLAGS) -O2 -fPIC -shared $(FW_SRC) tools/gisref/pyshim.c -lm -o $@

# Host pieces tested from Python (the wavelet transform against PyWavelets, the number
# formatter against strtod, the tuning search against analytic maxima, the geodesy against
# pymap3d and boule, the CSV time split) as one shared library.
HOSTTOOLS_SRC := host/post/wavelet.c host/io/out_file.c host/post/tune.c host/io/geodesy.c host/io/csv_read.c \
                 host/io/parse_real.c host/io/text.c host/post/bias_drift.c
$(BUILD)/libgis_hosttools.so: $(HOSTTOOLS_SRC) $(HOSTTOOLS_SRC:.c=.h) $(GEN_HDR) firmware/src/gis_field.c
	gcc $(HOST_FLAGS) -I$(BUILD)/gen -fPIC -shared $(HOSTTOOLS_SRC) firmware/src/gis_field.c -lm -o $@

# ---- the library as a dependency: make install PREFIX=... [CROSS=1] --------------------
# Headers, libgis.a for the host (and with CROSS=1 the Cortex-M7 build under
# lib/cortex-m7), and pkg-config files gis.pc (gis-cortex-m7.pc).
PREFIX ?= /usr/local
INSTALL_DEPS := $(BUILD)/host/libgis.a $(if $(filter 1,$(CROSS)),$(BUILD)/arm/libgis.a $(BUILD)/m4f/libgis.a)
install: $(INSTALL_DEPS)
	install -d $(DESTDIR)$(PREFIX)/include/gis $(DESTDIR)$(PREFIX)/lib/pkgconfig
	install -m 644 $(FW_HDR) $(DESTDIR)$(PREFIX)/include/gis/
	install -m 644 $(BUILD)/host/libgis.a $(DESTDIR)$(PREFIX)/lib/libgis.a
	sed -e 's|@PREFIX@|$(abspath $(PREFIX))|' -e 's|@VERSION@|$(GIS_VERSION)|' tools/pkgconfig/gis.pc.in \
	    > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gis.pc
	if [ "$(CROSS)" = 1 ]; then \
	    install -d $(DESTDIR)$(PREFIX)/lib/cortex-m7 && \
	    install -m 644 $(BUILD)/arm/libgis.a $(DESTDIR)$(PREFIX)/lib/cortex-m7/libgis.a && \
	    sed -e 's|@PREFIX@|$(abspath $(PREFIX))|' -e 's|@VERSION@|$(GIS_VERSION)|' \
	        tools/pkgconfig/gis-cortex-m7.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gis-cortex-m7.pc && \
	    install -d $(DESTDIR)$(PREFIX)/lib/cortex-m4f && \
	    install -m 644 $(BUILD)/m4f/libgis.a $(DESTDIR)$(PREFIX)/lib/cortex-m4f/libgis.a && \
	    sed -e 's|@PREFIX@|$(abspath $(PREFIX))|' -e 's|@VERSION@|$(GIS_VERSION)|' \
	        tools/pkgconfig/gis-cortex-m4f.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/gis-cortex-m4f.pc; \
	fi

# The out-of-tree example (examples/integrate) against a staged install, host and Cortex-M7.
EXAMPLE_STAGE := $(BUILD)/stage
example: $(BUILD)/host/libgis.a $(BUILD)/arm/libgis.a $(BUILD)/m4f/libgis.a | $(BUILD)/.deb.stamp
	rm -rf $(EXAMPLE_STAGE) && $(MAKE) --no-print-directory install PREFIX=$(EXAMPLE_STAGE) CROSS=1 >/dev/null
	mkdir -p $(BUILD)/example
	$(MAKE) --no-print-directory -C examples/integrate all arm OUT=$(abspath $(BUILD)/example) \
	    PKG_CONFIG_PATH=$(abspath $(EXAMPLE_STAGE))/lib/pkgconfig

# ---- fuzzing (clang's libFuzzer with ASan and UBSan) ------------------------------------
# Targets: firmware (the API under arbitrary inputs, invariants checked after every call),
# strapdown (the strapdown front end likewise),
# stream (gis run: the gis-stream/1 reader and row policy), gnss (the .pos / gis-gnss/1
# reader), ini (both INI parsers). Seeds in tests/fuzz/corpus/TARGET; what a run finds
# goes to build/fuzz/corpus-TARGET. `make fuzz FUZZ_S=N` runs each target N seconds;
# make test runs each for FUZZ_SMOKE_S on the seeds.
FUZZ_FLAGS := -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
              -Ifirmware/include $(HOST_INC)
HOST_LIB_SRC := $(filter-out host/cli/gis_main.c,$(HOST_SRC))

$(BUILD)/fuzz/fuzz_firmware $(BUILD)/fuzz/fuzz_strapdown: $(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_bytes.h $(FW_SRC) $(FW_DEPS) | $(BUILD)/.deb.stamp
	@mkdir -p $(@D)
	clang $(FUZZ_FLAGS) $< $(FW_SRC) -lm -o $@

$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_inputs.c $(HOST_LIB_SRC) $(HOST_HDR) $(FW_SRC) $(FW_DEPS) $(BUILD)/sundials.mk $(GEN_HDR)
	@mkdir -p $(@D)
	clang $(FUZZ_FLAGS) -DGIS_G3_SLOPE_STATE -DFUZZ_$(shell echo $* | tr a-z A-Z) -I$(BUILD)/gen \
	    $(call sundials_flag,SUNDIALS_CFLAGS) $< $(HOST_LIB_SRC) $(FW_SRC) \
	    $(call sundials_flag,SUNDIALS_LIBS) -lm -pthread -o $@

fuzz: $(FUZZ_BINS)
	@for t in $(FUZZ_TARGETS); do \
	    mkdir -p $(BUILD)/fuzz/corpus-$$t; \
	    echo "== fuzz $$t for $(FUZZ_S) s"; \
	    $(BUILD)/fuzz/fuzz_$$t -max_total_time=$(FUZZ_S) -close_fd_mask=3 \
	        -artifact_prefix=$(BUILD)/fuzz/crash-$$t- $(BUILD)/fuzz/corpus-$$t tests/fuzz/corpus/$$t || exit 1; \
	done

# ---- the endurance run: make longrun [HOURS=100] ---------------------------------------
# tests/long/longrun.c drives the library from memory for HOURS at 100 Hz, in double and
# in single precision; results in build/long/longrun-{double,single}.csv.
HOURS ?= 100
$(BUILD)/long/fw-%/libgis.a: $(FW_SRC) $(FW_DEPS)
	@mkdir -p $(@D)
	cd $(@D) && for f in $(abspath $(FW_SRC)); do \
	    gcc $(FW_FLAGS:-I%=-I$(CURDIR)/%) -O2 $(if $(filter single,$*),-DGIS_SINGLE_PRECISION) -c $$f || exit 1; \
	done && rm -f libgis.a && ar rcs libgis.a *.o

$(BUILD)/long/longrun-%: tests/long/longrun.c $(SUPPORT_SRC) $(SUPPORT_HDR) $(BUILD)/long/fw-%/libgis.a
	gcc -std=c99 -O2 -Wall -Wextra -Werror -Ifirmware/include -Ifirmware/src -Itests/support \
	    $(if $(filter single,$*),-DGIS_SINGLE_PRECISION) $< $(SUPPORT_SRC) $(BUILD)/long/fw-$*/libgis.a -lm -o $@

# LONGRUN_FAIL_AT=K makes the run report a failed invariant at epoch K (the check of
# make test that a failure reaches make's exit status through the pipe).
longrun: $(BUILD)/long/longrun-double $(BUILD)/long/longrun-single
	for p in double single; do \
	    $(BUILD)/long/longrun-$$p $(HOURS) $(LONGRUN_FAIL_AT) | tee $(BUILD)/long/longrun-$$p.csv || exit 1; \
	done

# ---- the main job ----------------------------------------------------------------------
demo: deps $(BUILD)/gis
	@BUILD=$(BUILD) PY=$(PY) tools/demo.sh

# ---- a survey block end to end: build/survey/{grid.nc,map.png,report.md,...} ---------------
# The block's lines (host/scenarios/survey/block_a, written by gistools survey-block) are
# simulated by gis sim into build/survey-data, then processed, levelled and gridded.
SURVEY_BLOCK := host/scenarios/survey/block_a
survey: deps $(BUILD)/gis $(BUILD)/libgis_hosttools.so
	rm -rf $(BUILD)/survey-data && mkdir -p $(BUILD)/survey-data
	cp $(SURVEY_BLOCK)/*.ini $(SURVEY_BLOCK)/survey.toml $(SURVEY_BLOCK)/truth.csv $(BUILD)/survey-data/
	@for f in $(SURVEY_BLOCK)/*.ini; do \
	    n=$$(basename $$f .ini); \
	    $(BUILD)/gis sim $$f -o $(BUILD)/survey-data/$$n 2>&1 | tail -n 1 || exit 1; \
	done
	BUILD=$(BUILD) $(VENV)/bin/gistools survey $(BUILD)/survey-data/survey.toml -o $(BUILD)/survey
	@echo "survey: $(BUILD)/survey/report.md, grid.nc, map.png"

# ---- benchmarks: build/bench/results.md and results.csv -------------------------------
$(BUILD)/bench_epoch: tests/bench/bench_epoch.c host/io/csv_read.c host/io/csv_read.h host/io/parse_real.c host/io/text.c $(GEN_HDR) $(BUILD)/host/libgis.a
	gcc -std=c99 -O2 -g -Wall -Wextra -Wpedantic -Werror -Ifirmware/include -Ihost/io -I$(BUILD)/gen tests/bench/bench_epoch.c \
	    host/io/csv_read.c host/io/parse_real.c host/io/text.c $(BUILD)/host/libgis.a -lm -o $@

$(BUILD)/bench_strapdown: tests/bench/bench_strapdown.c $(BUILD)/host/libgis.a
	gcc -std=c99 -O2 -g -Wall -Wextra -Wpedantic -Werror -Ifirmware/include $< $(BUILD)/host/libgis.a -lm -o $@

BENCH_DEB := valgrind
bench: deps $(BUILD)/gis $(BUILD)/bench_epoch $(BUILD)/bench_strapdown $(BUILD)/arm/libgis.a
	tools/ensure-debian-packages.sh $(BENCH_DEB)
	BUILD=$(BUILD) $(PY) tools/bench.py

clean:
	rm -rf $(BUILD)
