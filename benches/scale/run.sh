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

# shellcheck source=benches/pinocchio/build.sh
. "$repo/benches/pinocchio/build.sh"
pinocchio_env "$venv"
EXAMPLE_ROBOT_DATA="$pinocchio_prefix/share/example-robot-data/robots"
export EXAMPLE_ROBOT_DATA
if [ ! -d "$EXAMPLE_ROBOT_DATA" ]; then
    echo "example-robot-data's robots not found at $EXAMPLE_ROBOT_DATA" >&2
    exit 3
fi

mkdir -p "$out"
exe="$here/build/fk_scale"
build_against_pinocchio "$here/fk_scale.cpp" "$exe"

# shellcheck source=benches/wbc_binary.sh
. "$repo/benches/wbc_binary.sh"
wbc_binary "$repo"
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
