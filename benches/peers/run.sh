#!/usr/bin/env bash
# Side-by-side benchmark of wbc, placo, mink and pink on HOAP-3 (benches/peers/README.md).
#
# Creates the peers' virtual environment (VENV, default benches/peers/.venv), installs
# the peers (requirements.txt) and wbc built from this checkout into it, records the
# walk, runs every controller on it one after the other and prints the tables.
# OUT (default results/<date-time>) receives one JSON per controller; STEPS limits the
# steps of each run (default: the whole 10 s walk).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$here/.venv}"
out="${OUT:-$here/results/$(date +%Y%m%d-%H%M%S)}"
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
"$py" record.py
"$py" bench_wbc.py --out "$out" "${steps[@]}"
"$py" bench_wbc.py --out "$out" --solver stabilizer-off "${steps[@]}"
"$py" bench_placo.py --out "$out" "${steps[@]}"
"$py" bench_mink.py --out "$out" --solver daqp "${steps[@]}"
"$py" bench_mink.py --out "$out" --solver quadprog "${steps[@]}"
"$py" bench_pink.py --out "$out" --solver daqp "${steps[@]}"
"$py" bench_pink.py --out "$out" --solver quadprog "${steps[@]}"
"$py" report.py "$out" --markdown "$out/report.md"
