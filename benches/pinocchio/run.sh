#!/usr/bin/env bash
# Side-by-side kinematics timing of wbc and Pinocchio on models/hoap3.urdf.
#
# Pinocchio is timed on the fixed-base model (as wbc's) and on the free-flyer
# model, both built with -O3 -march=native.
#
# Installs Pinocchio's wheel and the header-only packages it needs into the
# virtual environment (VENV, default: .venv of the repository), builds
# fk_bench.cpp with g++ against them, builds `wbc` in release, runs both and
# prints the ratios. ITERATIONS (default 200000) sets the calls timed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${VENV:-$repo/.venv}"
iterations="${ITERATIONS:-200000}"
urdf="$repo/models/hoap3.urdf"

if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet pin cmeel-eigen cmeel-urdfdom-headers

# shellcheck source=benches/pinocchio/build.sh
. "$here/build.sh"
pinocchio_env "$venv"
exe="$here/build/fk_bench"
build_against_pinocchio "$here/fk_bench.cpp" "$exe"

(cd "$repo" && cargo build --release --quiet -p wbc-cli)
wbc="$repo/target/release/wbc"

# The frames and the start posture of models/hoap3.robot.toml.
mapfile -t robot_args < <("$venv/bin/python" -c '
import wbc.robot
r = wbc.robot.load("hoap3")
print(r.frames.left_foot); print(r.frames.right_foot); print(r.frames.body)
for name, value in r.start.items():
    print(f"{name}={value!r}")
')
pin_json="$("$exe" "$urdf" "$iterations" "${robot_args[@]}")"
wbc_json="$("$wbc" bench-compare --model "$urdf" --config "$repo/models/hoap3.toml" --iterations "$iterations")"
echo "pinocchio: $pin_json"
echo "wbc:       $wbc_json"

python3 - "$pin_json" "$wbc_json" <<'PY'
import json, sys
p, w = json.loads(sys.argv[1]), json.loads(sys.argv[2])
pk, pf = p["kinematics_ns"], p["free_flyer"]["kinematics_ns"]
print(f"pinocchio kinematics (FK + frames + 3 Jacobians + CoM Jacobian): {pk:9.1f} ns fixed base, {pf:.1f} ns free flyer")
print(f"wbc kinematics (FK + 3 Jacobians + CoM Jacobian in R_FOOT):       {w['kinematics_ns']:9.1f} ns")
print(f"wbc whole step (walking, stabilizer on):                          {w['step_ns']:9.1f} ns")
print(f"forward kinematics alone: pinocchio {p['fk_frames_ns']:.1f} ns, wbc {w['fk_ns']:.1f} ns")
print(f"ratio wbc kinematics / pinocchio kinematics: {w['kinematics_ns'] / pk:.2f}")
print(f"ratio wbc step / pinocchio kinematics:       {w['step_ns'] / pk:.2f} fixed base, {w['step_ns'] / pf:.2f} free flyer")
print(f"stack resolutions per step over a 10 s walk: mean {w['resolutions_mean']:.4f}, max {w['resolutions_max']}")
PY
