#!/usr/bin/env bash
# Side-by-side benchmark of wbc, placo, mink and pink on a walking humanoid: HOAP-3,
# or the Unitree G1 with ROBOT=g1 (the README's section "Against placo, mink and pink").
#
# Creates the peers' virtual environment (VENV, default benches/peers/.venv), installs
# the peers (requirements.txt) and wbc built from this checkout into it, records the
# robot's walk, runs every controller on it one after the other and prints the tables.
# OUT (default results/<robot>-<date-time>) receives one JSON per controller; STEPS
# limits the steps of each run (default: the whole 10 s walk).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$here/.venv}"
robot="${ROBOT:-hoap3}"
out="${OUT:-$here/results/$robot-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
steps=()
if [ -n "${STEPS:-}" ]; then steps=(--steps "$STEPS"); fi

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
py="$venv/bin/python"
"$py" -m pip install --quiet --upgrade pip
"$py" -m pip install --quiet -r "$here/requirements.txt"
if [ -z "${SKIP_WBC_INSTALL:-}" ]; then
    "$py" -m pip install --quiet "$repo"
fi

cd "$here"
mkdir -p "$out"
"$py" -c 'import json, sys, harness; json.dump(harness.machine(), open(sys.argv[1], "w"), indent=2)' \
    "$out/machine.json"
on=(--robot "$robot" --out "$out")
"$py" record.py --robot "$robot"
"$py" bench_wbc.py "${on[@]}" "${steps[@]}"
"$py" bench_wbc.py "${on[@]}" --solver stabilizer-off "${steps[@]}"
"$py" bench_placo.py "${on[@]}" "${steps[@]}"
"$py" bench_mink.py "${on[@]}" --solver daqp "${steps[@]}"
"$py" bench_mink.py "${on[@]}" --solver quadprog "${steps[@]}"
"$py" bench_pink.py "${on[@]}" --solver daqp "${steps[@]}"
"$py" bench_pink.py "${on[@]}" --solver quadprog "${steps[@]}"
"$py" report.py "$out" --markdown "$out/report.md"
