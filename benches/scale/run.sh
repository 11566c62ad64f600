#!/usr/bin/env bash
# Cost against robot size, wbc beside Pinocchio on the same URDF files: the
# synthetic chains, trees and humanoids and the robots of
# benches/scale/models.toml (HOAP-3, and the Unitree G1, TALOS and iCub of the
# PyPI package example-robot-data, read where pip installed them).
#
# wbc: `wbc bench-scale` (kinematics and whole step). Pinocchio: fk_scale.cpp
# (the same kinematics, fixed base and free flyer), built from its PyPI wheel
# with -O3 -march=native. In each of ROUNDS rounds (default 3), every model is
# timed by wbc, then at once by Pinocchio, so that both see the same load.
#
# Writes OUT/scale.csv (one row per model and round; OUT defaults to
# benches/scale/out), then docs/figures/scale.png and .pdf and the table of
# medians over the rounds with the fitted exponents (OUT/summary.md).
# ITERATIONS (default 20000) kinematics calls and STEPS (default 5000) steps
# are timed per model; VENV (default .venv of the repository) gets the
# Python packages; WBC names a wbc binary to use instead of building one.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$repo/.venv}"
out="${OUT:-$here/out}"
iterations="${ITERATIONS:-20000}"
steps="${STEPS:-5000}"
rounds="${ROUNDS:-3}"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet -r "$here/requirements.txt"

prefix="$(ls -d "$venv"/lib/python3*/site-packages/cmeel.prefix | head -n 1)"
inc="$prefix/include"
lib="$prefix/lib"
export LD_LIBRARY_PATH="$lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
EXAMPLE_ROBOT_DATA="$prefix/share/example-robot-data/robots"
export EXAMPLE_ROBOT_DATA
if [ ! -d "$EXAMPLE_ROBOT_DATA" ]; then
    echo "example-robot-data's robots not found at $EXAMPLE_ROBOT_DATA" >&2
    exit 3
fi

# Pinocchio's compile definitions (from its CMake config); the algorithms
# header-only so that -march=native applies to them, Eigen's alignment pinned
# to the wheel's.
mkdir -p "$here/build" "$out"
exe="$here/build/fk_scale"
if [ ! -x "$exe" ] || [ "$here/fk_scale.cpp" -nt "$exe" ]; then
    echo "building $exe (a minute or two)..." >&2
    g++ -std=c++17 -O3 -march=native -DNDEBUG \
        -DEIGEN_MAX_ALIGN_BYTES=16 -DEIGEN_MALLOC_ALREADY_ALIGNED=1 \
        -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
        -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0 \
        -I"$inc" -I"$inc/eigen3" -I"$inc/urdfdom_headers" -I"$inc/urdfdom" \
        "$here/fk_scale.cpp" -o "$exe" \
        -L"$lib" -Wl,-rpath,"$lib" \
        -lpinocchio_parsers -lpinocchio_default -lurdfdom_model \
        -lboost_filesystem -lboost_serialization -lconsole_bridge
fi

if [ -n "${WBC:-}" ]; then
    wbc="$WBC"
else
    (cd "$repo" && cargo build --release --quiet --locked -p wbc-cli)
    wbc="$repo/target/release/wbc"
fi
manifest="$here/models.toml"

# The models, their URDF files (the synthetic ones written to OUT/urdf) and frames.
"$wbc" bench-scale --manifest "$manifest" --list --urdf-dir "$out/urdf" >"$out/models.csv"

csv="$out/scale.csv"
"$venv/bin/python" "$here/scale.py" header >"$csv"
for round in $(seq 1 "$rounds"); do
    tail -n +2 "$out/models.csv" | while IFS=, read -r name family joints urdf left right body step; do
        echo "round $round/$rounds: $name ($joints joints)" >&2
        w="$("$wbc" bench-scale --manifest "$manifest" --only "$name" --json \
            --iterations "$iterations" --steps "$steps")"
        p="$("$exe" "$urdf" "$left" "$right" "$body" "$iterations")"
        "$venv/bin/python" "$here/scale.py" row --round "$round" "$w" "$p" >>"$csv"
    done
done

"$venv/bin/python" "$here/scale.py" plot "$csv" \
    --figure "$repo/docs/figures/scale" --summary "$out/summary.md"
cat "$out/summary.md"
