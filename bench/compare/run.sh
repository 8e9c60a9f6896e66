#!/usr/bin/env bash
# The comparison harness: pdac's emitted code against Pinocchio 4.1.0 and MuJoCo 4.0.1
# on the same URDFs and the same random states, timed in one interleaved run on one core.
#
#   bench/compare/run.sh            # everything, from a clean clone; writes docs/BENCHMARKS.md
#   bench/compare/run.sh --no-doc   # the same, table to stdout and build/table.md only
#
# Needs python3 (3.11 tested) with venv and pip, g++/gcc (12 tested), cargo, taskset, network
# access to PyPI and crates.io. Everything it builds goes to bench/compare/build/ and
# bench/compare/.venv/ (both git-ignored) and to CARGO_TARGET_DIR (default
# bench/compare/build/target). Environment: CORE (default 1), ROUNDS (10), BATCHES (10),
# BATCH_MS (2): see harness.py. Not part of `cargo test`.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
VENV="$HERE/.venv"
# The exact command, for the section it writes.
export PDAC_COMPARE_COMMAND="${CARGO_TARGET_DIR:+CARGO_TARGET_DIR=$CARGO_TARGET_DIR }bench/compare/run.sh${*:+ $*}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$BUILD/target}"
WRITE_DOC=1
[[ "${1:-}" == "--no-doc" ]] && WRITE_DOC=0
mkdir -p "$BUILD/bin"
NICE="nice -n 10"

echo "== 1. Python venv: pin, mujoco and the headers Pinocchio's wheel leaves out"
if [[ ! -x "$VENV/bin/python" ]]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q pin==4.1.0 mujoco==4.0.1 cmeel-eigen==3.4.1 cmeel-urdfdom-headers==3.0.0 numpy
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
PREFIX="$SITE/cmeel.prefix"
MJ="$SITE/mujoco"

echo "== 2. our side: derive and emit the code for each URDF (pdac-compare-gen)"
(cd "$HERE/rust" && $NICE cargo build --release -p pdac-compare-gen)
"$CARGO_TARGET_DIR/release/pdac-compare-gen" "$ROOT" "$BUILD"

echo "== 3. the Rust timer of the emitted code (-C target-cpu=native, fat LTO)"
TIMER_TARGET="$CARGO_TARGET_DIR/native"
(cd "$HERE/rust" && RUSTFLAGS="-C target-cpu=native" CARGO_TARGET_DIR="$TIMER_TARGET" \
    $NICE cargo build --release -p pdac-compare-timer)
export PDAC_TIMER="$TIMER_TARGET/release/pdac-compare-timer"

# Each C/C++ program is compiled once: again only when its source is newer than the binary.
stale() { [[ ! -x "$1" || "$2" -nt "$1" ]]; }
# Pinocchio's compile definitions, from cmeel.prefix/lib/cmake/pinocchio/pinocchioTargets.cmake.
PIN_DEFS=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DNDEBUG)
PIN_INC=(-I"$PREFIX/include" -I"$PREFIX/include/eigen3")

echo "== 4. Pinocchio, header-only, -O3 -march=native (model rebuilt from a dump)"
if stale "$BUILD/bin/pin_native" "$HERE/pin_bench.cpp"; then
    $NICE g++ -std=c++17 -O3 -march=native -w "${PIN_DEFS[@]}" "${PIN_INC[@]}" \
        "$HERE/pin_bench.cpp" -o "$BUILD/bin/pin_native"
fi

echo "== 5. Pinocchio, the wheel's libpinocchio_default and URDF parser, -O3"
if stale "$BUILD/bin/pin_lib" "$HERE/pin_bench.cpp"; then
    $NICE g++ -std=c++17 -O3 -w "${PIN_DEFS[@]}" -DPIN_LIB -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
        -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
        -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
        "${PIN_INC[@]}" -I"$PREFIX/include/urdfdom_headers" "$HERE/pin_bench.cpp" \
        -o "$BUILD/bin/pin_lib" -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" \
        -lpinocchio_default -lpinocchio_parsers
fi

echo "== 6. MuJoCo, the wheel's libmujoco.so.4.0.1, -O2"
if stale "$BUILD/bin/mj_bench" "$HERE/mj_bench.c"; then
    gcc -std=c11 -O2 -Wall -I"$MJ/include" "$HERE/mj_bench.c" -o "$BUILD/bin/mj_bench" \
        -L"$MJ" -l:libmujoco.so.4.0.1 -Wl,-rpath,"$MJ" -lm
fi

echo "== 7. states, numerical agreement, interleaved timing"
PY="$VENV/bin/python"
$PY "$HERE/harness.py" prepare
$PY "$HERE/harness.py" check
$PY "$HERE/harness.py" time
$PY "$HERE/harness.py" compile-times
if [[ $WRITE_DOC == 1 ]]; then
    $PY "$HERE/harness.py" write-doc
fi
