#!/usr/bin/env bash
# Side-by-side kinematics timing of wbc and Pinocchio on models/hoap3.urdf.
#
# Pinocchio is timed on the fixed-base model (as wbc's) and on the free-flyer
# model, both built with -O3 -march=native, three ways (fk_bench.cpp); its
# figure is the fastest, which places only the three frames the Jacobians are
# of (a controller reading those frames needs no other).
#
# Installs Pinocchio's wheel and the header-only packages it needs into the
# virtual environment (VENV, default: .venv of the repository), builds
# fk_bench.cpp with g++ against them, builds `wbc` in release, runs both and
# prints the ratios. ITERATIONS (default 200000) sets the calls timed.
#
# The two programs run one after the other ROUNDS times (default 5), pinned
# to CPU 1 where taskset is found: on a shared machine whose speed changes
# from minute to minute, each round's ratio compares two runs a few seconds
# apart. The figures printed are the medians over the rounds (each time, and
# each round's ratio), with the rounds' range.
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
rounds="${ROUNDS:-5}"
pin_cmd=("$exe" "$urdf" "$iterations" "${robot_args[@]}")
wbc_cmd=("$wbc" bench-compare --model "$urdf" --config "$repo/models/hoap3.toml" --iterations "$iterations")
if command -v taskset >/dev/null 2>&1 && taskset -c 1 true 2>/dev/null; then
    pin_cmd=(taskset -c 1 "${pin_cmd[@]}")
    wbc_cmd=(taskset -c 1 "${wbc_cmd[@]}")
fi
results="$(mktemp)"
trap 'rm -f "$results"' EXIT
for r in $(seq 1 "$rounds"); do
    pin_json="$("${pin_cmd[@]}")"
    wbc_json="$("${wbc_cmd[@]}")"
    echo "round $r pinocchio: $pin_json"
    echo "round $r wbc:       $wbc_json"
    printf '%s\n%s\n' "$pin_json" "$wbc_json" >>"$results"
done

python3 - "$results" <<'PY'
import json, statistics, sys

lines = [json.loads(x) for x in open(sys.argv[1], encoding="utf-8") if x.strip()]
rounds = list(zip(lines[0::2], lines[1::2]))
med = statistics.median


def fig(f):
    """Median over the rounds, and the rounds' range."""
    v = [f(p, w) for p, w in rounds]
    return med(v), min(v), max(v)


pk = fig(lambda p, w: p["kinematics_ns"])
pf = fig(lambda p, w: p["free_flyer"]["kinematics_ns"])
wk = fig(lambda p, w: w["kinematics_ns"])
ws = fig(lambda p, w: w["step_ns"])
rk = fig(lambda p, w: w["kinematics_ns"] / p["kinematics_ns"])
rs = fig(lambda p, w: w["step_ns"] / p["kinematics_ns"])
rf = fig(lambda p, w: w["step_ns"] / p["free_flyer"]["kinematics_ns"])
pfk = fig(lambda p, w: p["fk_frames_ns"])
wfk = fig(lambda p, w: w["fk_ns"])
w = rounds[-1][1]
print(f"{len(rounds)} rounds, one after the other; medians over them, (range)")
print(f"pinocchio kinematics (FK, 3 frames, their Jacobians, CoM Jacobian): {pk[0]:9.1f} ns fixed base ({pk[1]:.0f}-{pk[2]:.0f}), {pf[0]:.1f} ns free flyer ({pf[1]:.0f}-{pf[2]:.0f})")
print(f"wbc kinematics (FK + 3 Jacobians + CoM Jacobian in R_FOOT):       {wk[0]:9.1f} ns ({wk[1]:.0f}-{wk[2]:.0f})")
print(f"wbc whole step (walking, stabilizer on):                          {ws[0]:9.1f} ns ({ws[1]:.0f}-{ws[2]:.0f})")
print(f"forward kinematics, every frame placed: pinocchio {pfk[0]:.1f} ns, wbc {wfk[0]:.1f} ns")
print(f"ratio wbc kinematics / pinocchio kinematics: {rk[0]:.2f} ({rk[1]:.2f}-{rk[2]:.2f})")
print(f"ratio wbc step / pinocchio kinematics:       {rs[0]:.2f} fixed base ({rs[1]:.2f}-{rs[2]:.2f}), {rf[0]:.2f} free flyer ({rf[1]:.2f}-{rf[2]:.2f})")
print(f"stack resolutions per step over a 10 s walk: mean {w['resolutions_mean']:.4f}, max {w['resolutions_max']}")
PY
