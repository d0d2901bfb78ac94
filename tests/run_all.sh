#!/usr/bin/env bash
# Run every test of the project and end with one line: "tests: N passed, M failed".
#   - Unity tests of the flight library: native, with the host's slope state, under
#     ASan+UBSan, on an emulated Cortex-M7 (QEMU mps2-an500, semihosting) and in single
#     precision on an emulated Cortex-M4F (QEMU mps2-an386);
#   - checks on the library objects: no heap/stdio/process symbols, no mutable globals,
#     per-epoch stack within its limit;
#   - coverage of firmware/ against its floors (gcovr); static analysis (gcc -fanalyzer,
#     cppcheck's MISRA C:2012), each also run once on a known-bad file that must give a
#     finding; the endurance run's harness (a forced failure must fail make); a fuzzing
#     smoke per libFuzzer target; the out-of-tree example against make install;
#   - the golden-fixture regeneration check;
#   - pytest: the Python tools and the gis command line;
#   - coverage of host/ by the command-line tests against its floors.
# Called by `make test` with BUILD, PY and TEST_NAMES set.
set -u
BUILD=${BUILD:-build}
PY=${PY:-.venv/bin/python}
LOG=$BUILD/test-logs
mkdir -p "$LOG"
passed=0
failed=0
QEMU_TIMEOUT=${QEMU_TIMEOUT:-1200}
PER_EPOCH_STACK_LIMIT=1536

count_unity() { # name logfile exit-status
    local name=$1 log=$2 rc=$3 line n f
    line=$(grep -E '^[0-9]+ Tests [0-9]+ Failures [0-9]+ Ignored' "$log" | tail -n 1)
    if [ -z "$line" ]; then
        echo "FAIL $name: no Unity summary (crashed or timed out, exit $rc); see $log"
        failed=$((failed + 1))
        return
    fi
    n=$(echo "$line" | awk '{print $1}')
    f=$(echo "$line" | awk '{print $3}')
    ig=$(echo "$line" | awk '{print $5}')
    # an ignored test (a check that has no meaning in single precision, stated in the
    # test) is neither passed nor failed
    passed=$((passed + n - f - ig))
    failed=$((failed + f))
    if [ "$f" -ne 0 ] || [ "$rc" -ne 0 ]; then
        grep -E ':FAIL' "$log" | sed "s|^|  [$name] |"
        if [ "$f" -eq 0 ]; then
            echo "FAIL $name: exit status $rc with no failed test; see $log"
            failed=$((failed + 1))
        fi
    fi
    printf '%-34s %s\n' "$name" "$line"
}

check() { # name command...
    local name=$1 log
    shift
    log="$LOG/check_$(echo "$name" | tr -c 'a-zA-Z0-9\n' '_').log"
    if "$@" >"$log" 2>&1; then
        passed=$((passed + 1))
        printf '%-34s ok\n' "$name"
    else
        failed=$((failed + 1))
        printf '%-34s FAILED\n' "$name"
        sed 's/^/  /' "$log"
    fi
}

for t in $TEST_NAMES; do
    "$BUILD/host/tests/test_$t" >"$LOG/host_$t.log" 2>&1
    count_unity "host/$t" "$LOG/host_$t.log" $?
done
for t in $TEST_NAMES; do
    "$BUILD/host12/tests/test_$t" >"$LOG/host12_$t.log" 2>&1
    count_unity "host+slope-state/$t" "$LOG/host12_$t.log" $?
done
for t in $TEST_NAMES; do
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "$BUILD/asan/tests/test_$t" >"$LOG/asan_$t.log" 2>&1
    count_unity "asan+ubsan/$t" "$LOG/asan_$t.log" $?
done
# The suite on an emulated board: QEMU machine, build folder of the ELFs, log prefix, label.
qemu_suite() {
    local machine=$1 dir=$2 prefix=$3 label=$4 t
    for t in $TEST_NAMES; do
        timeout "$QEMU_TIMEOUT" qemu-system-arm -M "$machine" -nographic -monitor none -serial none \
            -semihosting-config enable=on,target=native -kernel "$BUILD/$dir/tests/test_$t.elf" \
            </dev/null >"$LOG/${prefix}_$t.log" 2>&1
        count_unity "$label/$t" "$LOG/${prefix}_$t.log" $?
    done
}
qemu_suite mps2-an500 arm m7 cortex-m7
# The same suite in single precision on an emulated Cortex-M4F (QEMU mps2-an386), against
# the M4F library; the tests state their float tolerances.
qemu_suite mps2-an386 m4f m4f cortex-m4f-single

# The flight library must not reach for the heap, stdio or process control, and must
# keep no mutable state of its own (all memory is the caller's).
forbidden='^(malloc|calloc|realloc|free|printf|fprintf|sprintf|snprintf|vprintf|puts|putchar|fputs|fwrite|fopen|fclose|exit|_exit|abort|sbrk|_sbrk|assert|__assert_fail|__assert_func)$'
archive_symbols() { # nm-tool [-u] archive: the symbol list, failing when nm cannot read it
    local out
    [ -s "${*: -1}" ] || { echo "no archive ${*: -1}"; return 1; }
    out=$("$@") || { echo "$1 failed on ${*: -1}"; return 1; }
    [ -n "$out" ] || { echo "$1 listed no symbols in ${*: -1}"; return 1; }
    printf '%s\n' "$out"
}
no_forbidden_symbols() { # nm-tool archive
    local bad syms
    syms=$(archive_symbols "$1" -u "$2") || { echo "$syms"; return 1; }
    bad=$(echo "$syms" | awk '{print $NF}' | grep -E "$forbidden" || true)
    [ -z "$bad" ] || { echo "forbidden symbols in $2: $bad"; return 1; }
    echo "undefined symbols of $2: $(echo "$syms" | awk '{print $NF}' | sort -u | tr '\n' ' ')"
}
no_mutable_globals() { # objdump-tool archive
    # data objects in writable sections (.data, .bss, common). A table of pointers that is
    # const lands in .data.rel.ro in a position-independent build: the loader writes its
    # relocations once and the section is read-only from then on (RELRO), so it is not state
    local bad syms
    [ -s "$2" ] || { echo "no archive $2"; return 1; }
    syms=$("$1" -t "$2" 2>&1) || { echo "$1 failed on $2"; return 1; }
    echo "$syms" | grep -q 'SYMBOL TABLE' || { echo "$1 listed no symbol table in $2"; return 1; }
    bad=$(echo "$syms" | grep -E '[[:space:]]O[[:space:]]+(\.data|\.bss|\*COM\*)' |
          grep -vE '[[:space:]]O[[:space:]]+\.data\.rel\.ro' | awk '{print $NF}' || true)
    [ -z "$bad" ] || { echo "writable data in $2: $bad"; return 1; }
}
check "host-lib: no heap/stdio/exit" no_forbidden_symbols nm "$BUILD/host/libgis.a"
check "m7-lib: no heap/stdio/exit" no_forbidden_symbols arm-none-eabi-nm "$BUILD/arm/libgis.a"
check "host-lib: no mutable globals" no_mutable_globals objdump "$BUILD/host/libgis.a"
check "m7-lib: no mutable globals" no_mutable_globals arm-none-eabi-objdump "$BUILD/arm/libgis.a"
check "m7-lib: per-epoch stack" python3 tools/stack_usage.py "$BUILD/arm/fw" gis_filter_step \
    --limit "$PER_EPOCH_STACK_LIMIT"
check "m7-lib: strapdown front end's stack" python3 tools/stack_usage.py "$BUILD/arm/fw" \
    gis_strapdown_step --limit "$PER_EPOCH_STACK_LIMIT"
check "m4f-lib: no heap/stdio/exit" no_forbidden_symbols arm-none-eabi-nm "$BUILD/m4f/libgis.a"
check "m4f-lib: no mutable globals" no_mutable_globals arm-none-eabi-objdump "$BUILD/m4f/libgis.a"
check "m4f-lib: per-epoch stack" python3 tools/stack_usage.py "$BUILD/m4f/fw" gis_filter_step \
    --limit "$PER_EPOCH_STACK_LIMIT"
check "m4f-lib: strapdown front end's stack" python3 tools/stack_usage.py "$BUILD/m4f/fw" \
    gis_strapdown_step --limit "$PER_EPOCH_STACK_LIMIT"
# the checks above must fail on a missing archive, and on one nm cannot read
missing_archive_fails() {
    local junk="$LOG/not-an-archive.a"
    echo "not an archive" >"$junk"
    ! no_forbidden_symbols nm "$BUILD/no-such-lib.a" && ! no_mutable_globals objdump "$BUILD/no-such-lib.a" &&
        ! no_forbidden_symbols nm "$junk" && ! no_mutable_globals objdump "$junk"
}
check "symbol checks fail without an archive" missing_archive_fails
# the mutable-state check must name a global and a function-local static of a known-bad file
mutable_check_finds_known_bad() {
    local out
    gcc -std=c99 -O2 -c tests/static/mutable_known_bad.c -o "$LOG/mutable_known_bad.o" &&
        ar rcs "$LOG/mutable_known_bad.a" "$LOG/mutable_known_bad.o" || return 1
    if out=$(no_mutable_globals objdump "$LOG/mutable_known_bad.a"); then
        echo "no finding on tests/static/mutable_known_bad.c"
        return 1
    fi
    echo "$out" | grep -q known_bad_counter && echo "$out" | grep -q hidden ||
        { echo "finding lacks a symbol: $out"; return 1; }
    echo "the mutable-state check names both known-bad symbols"
}
check "symbol checks: mutable known bad" mutable_check_finds_known_bad

# Coverage of firmware/ by the host Unity suite (gcovr). Floors set from the measured
# values (98.8 % of lines, 97.9 % of branches; 94.8 % and 85.1 % before test_config.c and
# test_edges.c) less a small margin; the report names every branch not taken
# (build/test-logs/coverage.txt), and the code says at each why it is not reached.
COV_LINE_FLOOR=98.0
COV_BRANCH_FLOOR=97.0
# gcovr's summary of the files under FILTER in DIR, held to a line and a branch floor.
coverage_against_floors() { # label filter dir line-floor branch-floor
    local out lines branches
    out=$("$PY" -m gcovr --root . --filter "$2" --print-summary "$3" | tail -n 3)
    echo "$out"
    lines=$(echo "$out" | sed -n 's/^lines: \([0-9.]*\)%.*/\1/p')
    branches=$(echo "$out" | sed -n 's/^branches: \([0-9.]*\)%.*/\1/p')
    echo "$1 coverage: lines $lines % (floor $4), branches $branches % (floor $5)"
    awk -v l="$lines" -v b="$branches" -v lf="$4" -v bf="$5" 'BEGIN { exit !(l + 0 >= lf && b + 0 >= bf) }'
}
coverage_floor() {
    find "$BUILD/cov" -name '*.gcda' -delete
    for t in $TEST_NAMES; do
        "$BUILD/cov/tests/test_$t" >/dev/null 2>&1 || { echo "coverage run of $t failed"; return 1; }
    done
    "$PY" -m gcovr --root . --filter 'firmware/' --txt "$LOG/coverage.txt" --txt-metric branch \
        "$BUILD/cov" >/dev/null
    coverage_against_floors firmware 'firmware/' "$BUILD/cov" "$COV_LINE_FLOOR" "$COV_BRANCH_FLOOR"
}
check "coverage: firmware lines, branches" coverage_floor
sed -n 's/^firmware coverage: /  firmware coverage: /p' "$LOG/check_coverage__firmware_lines__branches.log"

# Static analysis: gcc's -fanalyzer over the flight library and the host tools, every
# finding an error (leaks, use of uninitialised values, NULL dereferences, double frees).
analyzer() {
    local f sundials
    sundials=$(sed -n 's/^SUNDIALS_CFLAGS := //p' "$BUILD/sundials.mk")
    for f in firmware/src/*.c; do
        gcc -std=c99 -fanalyzer -Werror -Ifirmware/include -O1 -c "$f" -o /dev/null || return 1
    done
    for f in host/*/*.c; do
        # shellcheck disable=SC2086
        gcc -std=c99 -fanalyzer -Werror -Ifirmware/include -Ihost/cli -Ihost/io -Ihost/sim \
            -Ihost/post -I"$BUILD/gen" $sundials -DGIS_G3_SLOPE_STATE -O1 -c "$f" -o /dev/null || return 1
    done
    echo "gcc -fanalyzer: no findings in firmware/ and host/"
}
check "static analysis: gcc -fanalyzer" analyzer
# the analyzer must find the use after free of a known-bad file: a missing or broken
# analyzer fails here rather than passing the step above silently
analyzer_finds_known_bad() {
    local out
    if out=$(gcc -std=c99 -fanalyzer -Werror -O1 -c tests/static/analyzer_known_bad.c -o /dev/null 2>&1); then
        echo "gcc -fanalyzer gave no finding on tests/static/analyzer_known_bad.c"
        return 1
    fi
    echo "$out" | grep -q 'use after .free' || { echo "$out" | head -n 20; return 1; }
    echo "gcc -fanalyzer finds the known use after free"
}
check "static analysis: -fanalyzer known bad" analyzer_finds_known_bad

# MISRA C:2012 (cppcheck's addon) over firmware/: no finding beyond the deviations listed,
# with their reasons, in docs/misra-deviations.md; no plain cppcheck finding either. Each
# precision is checked as one configuration: left to itself cppcheck (2.10) checks both in
# one run and mixes their whole-program facts (a float[3] read at a double's offsets).
misra() {
    local out prec
    for prec in -UGIS_SINGLE_PRECISION -DGIS_SINGLE_PRECISION; do
        out=$(cppcheck --std=c99 "$prec" --addon=misra -Ifirmware/include --quiet \
            --suppressions-list=tools/misra-suppressions.txt firmware/src 2>&1)
        if [ -n "$out" ]; then
            echo "$prec: $out" | head -n 40
            return 1
        fi
    done
    echo "cppcheck + MISRA C:2012, double and float: no finding beyond docs/misra-deviations.md"
}
check "static analysis: cppcheck MISRA" misra
# cppcheck's MISRA addon must report the goto (rule 15.1) of a known-bad file
misra_finds_known_bad() {
    local out
    out=$(cppcheck --std=c99 --addon=misra --quiet --suppressions-list=tools/misra-suppressions.txt \
        tests/static/misra_known_bad.c 2>&1)
    echo "$out" | grep -q 'misra-c2012-15\.1' || { echo "no MISRA 15.1 finding: ${out:-(no output)}"; return 1; }
    echo "cppcheck's MISRA addon finds the known goto (15.1)"
}
check "static analysis: MISRA known bad" misra_finds_known_bad

# The endurance run's harness: a failed invariant (forced at epoch 5) must reach make's
# exit status through the tee of its recipe, and a short clean run must pass.
longrun_harness() {
    ${MAKE:-make} -s --no-print-directory longrun HOURS=0.01 >"$LOG/longrun_clean.log" 2>&1 ||
        { tail -n 5 "$LOG/longrun_clean.log"; return 1; }
    if ${MAKE:-make} -s --no-print-directory longrun HOURS=0.01 LONGRUN_FAIL_AT=5 >"$LOG/longrun_forced.log" 2>&1; then
        echo "make longrun exited 0 on a forced failure"
        return 1
    fi
    grep -q '^FAIL at epoch 5' "$LOG/longrun_forced.log" || { tail -n 5 "$LOG/longrun_forced.log"; return 1; }
    echo "make longrun: a clean run passes, a forced failure fails make"
}
check "longrun: failures reach make" longrun_harness

# Fuzzing smoke (libFuzzer with ASan and UBSan, `make fuzz` for longer runs): each target
# for FUZZ_SMOKE_S seconds from the committed seeds; a crash, a leak, undefined behaviour or
# a violated invariant of the filter fails it, and the input is kept as build/fuzz/crash-*.
fuzz_smoke() { # target
    local work="$BUILD/fuzz/smoke-$1"
    rm -rf "$work" && mkdir -p "$work"
    "$BUILD/fuzz/fuzz_$1" -max_total_time="${FUZZ_SMOKE_S:-6}" -close_fd_mask=3 \
        -artifact_prefix="$BUILD/fuzz/crash-$1-" "$work" "tests/fuzz/corpus/$1" 2>&1 | tail -n 3
    return "${PIPESTATUS[0]}"
}
for t in ${FUZZ_TARGETS:-}; do
    check "fuzz smoke: $t" fuzz_smoke "$t"
done

# the library as a dependency: examples/integrate built out of tree against `make install`
check "example: host build against make install" "$BUILD/example/integrate"
check "example: Cortex-M7 build against make install" test -s "$BUILD/example/integrate-m7.elf"

# golden-output change indicator: regenerating the fixtures must not change them
check "fixtures: regeneration unchanged" env PYTHONPATH=tools "$PY" -m gistools.fixtures --check tests/fixtures

# pytest: the Python tools and the command line of build/gis
GIS_BIN="$BUILD/gis" GIS_PYLIB="$BUILD/libgis_py.so" "$PY" -m pytest -q -p no:cacheprovider tests/py >"$LOG/pytest.log" 2>&1
prc=$?
summary=$(grep -E '(passed|failed|error)' "$LOG/pytest.log" | tail -n 1)
pp=$(echo "$summary" | grep -oE '[0-9]+ passed' | awk '{print $1}')
pf=$(echo "$summary" | grep -oE '[0-9]+ failed' | awk '{print $1}')
pe=$(echo "$summary" | grep -oE '[0-9]+ error' | awk '{print $1}')
ps=$(echo "$summary" | grep -oE '[0-9]+ skipped' | awk '{print $1}')
pp=${pp:-0}
# a skipped test is a failed one: make test installs everything the tests need, so a
# skip means a check that did not run
pf=$((${pf:-0} + ${pe:-0} + ${ps:-0}))
if [ "$prc" -ne 0 ] && [ "$pf" -eq 0 ]; then
    pf=1 # pytest failed without counting a test (collection error, no tests)
fi
passed=$((passed + pp))
failed=$((failed + pf))
printf '%-34s %s\n' "pytest" "${summary:-no summary (exit $prc)}"
[ "$pf" -eq 0 ] || grep -E '^(FAILED|ERROR)' "$LOG/pytest.log" | sed 's/^/  /'

# Coverage of host/: the instrumented build/gis through the command-line tests, against
# floors set from the measured values (87.7 % of lines, 74.2 % of branches) less a small
# margin: raise them as tests are added, never lower them.
HOST_COV_LINE_FLOOR=87.0
HOST_COV_BRANCH_FLOOR=73.5
host_coverage() {
    find "$BUILD/cov/host" -name '*.gcda' -delete
    GIS_BIN="$BUILD/cov/gis" GIS_PYLIB="$BUILD/libgis_py.so" "$PY" -m pytest -q -p no:cacheprovider \
        tests/py/test_cli.py tests/py/test_gnss_input.py tests/py/test_post.py tests/py/test_tune.py \
        tests/py/test_sim.py tests/py/test_strapdown.py tests/py/test_turns.py tests/py/test_noise_auto.py tests/py/test_qc.py tests/py/test_lag.py \
        >"$LOG/host_coverage_pytest.log" 2>&1 || { tail -n 5 "$LOG/host_coverage_pytest.log"; return 1; }
    "$PY" -m gcovr --root . --filter 'host/' --txt "$LOG/host_coverage.txt" "$BUILD/cov/host" >/dev/null
    coverage_against_floors host 'host/' "$BUILD/cov/host" "$HOST_COV_LINE_FLOOR" "$HOST_COV_BRANCH_FLOOR"
}
check "coverage: host lines, branches" host_coverage
sed -n 's/^host coverage: lines/  host coverage: lines/p' "$LOG/check_coverage__host_lines__branches.log"

echo "tests: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
