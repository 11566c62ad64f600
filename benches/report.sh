#!/usr/bin/env bash
# Every speed figure of the README's "Benchmarks" table, one run each, one
# after another, into OUT (default benches/out/report-<date>/): the step
# against Pinocchio's kinematics, the instructions per step and the time by
# stage, criterion's step
# (median and p99 of its samples), the hard-timed 1 kHz loop and its floor,
# the Python overhead, the MuJoCo loop's parts, the real-time factor of every
# wbc-sim experiment, and the cost against robot size with its exponents.
#
#   bash benches/report.sh            # about 15 minutes on a 2-core machine
#   SKIP="scale bench" bash benches/report.sh   # leave parts out
#
# Needs what each part needs: .venv with the wheel and the [sim] extra (the
# README's first command), valgrind for the instruction count, and the
# network's package registries once for Pinocchio. Timed parts are pinned to
# CPU 1 where they take one core; run it on an otherwise idle machine.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
out="${OUT:-$repo/benches/out/report-$(date -u +%Y%m%d-%H%M)}"
skip=" ${SKIP:-} "
py="$repo/.venv/bin/python"
mkdir -p "$out"
cd "$repo"

part() {
    case "$skip" in *" $1 "*) return 1 ;; esac
    echo "== $1 ($(date -u +%H:%M:%S))" | tee -a "$out/report.txt"
}

cargo build --release --quiet --locked -p wbc-cli

if part pinocchio; then
    bash benches/pinocchio/run.sh | tee "$out/pinocchio.txt" | tail -7 | tee -a "$out/report.txt"
fi

if part callgrind && command -v valgrind >/dev/null 2>&1; then
    WBC=target/release/wbc bash benches/callgrind_step.sh | tee "$out/callgrind.txt" \
        | sed -n 2p | tee -a "$out/report.txt"
fi

if part stages; then
    # A build of its own (the stage-timing feature), beside the plain one.
    CARGO_TARGET_DIR="$repo/target/stage-timing" cargo build --release --quiet --locked \
        -p wbc-cli --features stage-timing
    taskset -c 1 target/stage-timing/release/wbc bench-compare --iterations 200000 --stages \
        2>"$out/stages.txt" >"$out/stages.json"
    tee -a "$out/report.txt" <"$out/stages.txt"
fi

if part criterion; then
    cargo bench --quiet --locked -p wbc-benches --bench controller --no-run 2>/dev/null
    exe="$(ls -t target/release/deps/controller-* | grep -v '\.d$' | head -1)"
    taskset -c 1 "$exe" --bench "controller step|hierarchy" >"$out/criterion.txt" 2>&1
    "$py" - "$repo/target/criterion" <<'PY' | tee -a "$out/report.txt"
import json, math, statistics, sys
from pathlib import Path

for name in ("controller step (walk, stabilizer on)", "hierarchy 6+3+3+nq"):
    d = json.loads((Path(sys.argv[1]) / name / "new" / "sample.json").read_text())
    per = sorted(t / n for t, n in zip(d["times"], d["iters"]))
    p99 = per[math.ceil(0.99 * len(per)) - 1]  # nearest rank
    print(f"{name}: samples' median {statistics.median(per):.0f} ns, p99 {p99:.0f} ns")
PY
fi

if part bench; then
    target/release/wbc bench --duration 60s --reference walk --cpu 1 --mlock --fifo 80 \
        >"$out/bench.txt" 2>&1 || target/release/wbc bench --duration 60s --reference walk \
        --cpu 1 >"$out/bench.txt" 2>&1
    tail -14 "$out/bench.txt" | tee -a "$out/report.txt"
fi

if part python; then
    taskset -c 1 "$py" benches/python_overhead.py 50000 5 | tee "$out/python_overhead.txt" \
        | tail -3 | tee -a "$out/report.txt"
fi

if part loop; then
    MUJOCO_GL=egl "$py" benches/sim_loop.py walk --duration 10 --repeats 3 \
        | tee "$out/sim_loop.txt" | grep "real-time" | tee -a "$out/report.txt"
fi

if part sim; then
    MUJOCO_GL=egl "$repo/.venv/bin/wbc-sim" all --no-video --quiet --out "$out/sim" >/dev/null 2>&1 || true
    "$py" - "$out/sim" <<'PY' | tee -a "$out/report.txt"
import json, sys
from pathlib import Path

for f in sorted(Path(sys.argv[1]).glob("*/summary.json")):
    s = json.loads(f.read_text())
    print(f"{f.parent.name:24s} real-time factor {s['real_time_factor']:5.1f}")
PY
fi

if part scale; then
    ROUNDS="${ROUNDS:-3}" bash benches/scale/run.sh >"$out/scale.txt" 2>&1
    grep -E "^\| hoap3 |: b = " "$out/scale.txt" | tee -a "$out/report.txt" || true
fi

echo "report: $out/report.txt"
