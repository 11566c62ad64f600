#!/usr/bin/env bash
# Instructions per controller step, by stage: a speed figure that does not
# depend on the machine's load (valgrind counts instructions, not seconds; the
# same binary and inputs give the same count).
#
# Runs `wbc bench-compare` (HOAP-3, walking reference, stabilizer on: the
# first 10 s of the walk, then the timed steps) under callgrind, counting only
# inside `Controller::step`, and prints the instructions per step of the whole
# step and of each stage, with its share. ITERATIONS (default 2000) sets the
# timed steps; WBC names a wbc binary to use instead of building one (build it
# with debug information, as the release profile does, so that stages can be
# told apart).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
iterations="${ITERATIONS:-2000}"
if ! command -v valgrind >/dev/null 2>&1; then
    echo "valgrind not found (Debian: apt-get install valgrind)" >&2
    exit 3
fi
# shellcheck source=benches/wbc_binary.sh
. "$here/wbc_binary.sh"
wbc_binary "$repo"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

valgrind --tool=callgrind --callgrind-out-file="$out/callgrind.out" \
    --toggle-collect='*Controller*step_with_measured*' \
    "$wbc" bench-compare --model "$repo/models/hoap3.urdf" \
    --config "$repo/models/hoap3.toml" --iterations "$iterations" \
    >/dev/null 2>"$out/valgrind.log"
callgrind_annotate --inclusive=yes "$out/callgrind.out" >"$out/inclusive.txt" 2>/dev/null

python3 - "$out/inclusive.txt" <<'PY'
import re
import sys

# Inclusive instruction counts by function (the largest entry of each name).
counts: dict[str, int] = {}
calls: dict[str, int] = {}
for line in open(sys.argv[1], encoding="utf-8"):
    m = re.match(r"\s*([\d,]+)\s+\([\s\d.]+%\)\s+(?:=>\s+)?(.*?)(?:\s+\(([\d,]+)x\))?(?:\s+\[[^]]*\])?\s*$", line)
    if not m:
        continue
    n = int(m.group(1).replace(",", ""))
    name = m.group(2).split(":", 1)[-1]
    counts[name] = max(counts.get(name, 0), n)
    if m.group(3):
        calls[name] = max(calls.get(name, 0), int(m.group(3).replace(",", "")))


def find(pattern: str) -> tuple[int, int]:
    hits = [(counts[k], calls.get(k, 0)) for k in counts if re.search(pattern, k)]
    return max(hits) if hits else (0, 0)


total, _ = find(r"Controller::step_with_measured$")
# The solver runs once per step: its call count is the steps counted.
_, steps = find(r"ActiveSet::solve$")
if steps == 0:
    sys.exit("no controller step was counted (a binary without symbols?)")
stages = [
    ("forward kinematics", r"kinematics::forward_kinematics(_of)?$"),
    ("active-set solve (hierarchy and limits)", r"ActiveSet::solve$"),
    ("  hierarchy: operational levels", r"Hierarchy::push$"),
    ("  hierarchy: joint-space level", r"Hierarchy::push_joint_space$"),
    ("  joint intervals", r"Limits::ranges?$"),
    ("task: relative feet pose", r"RelativeFramePoseTask as .*Task>::compute$"),
    ("task: CoM", r"ComTask as .*Task>::compute$"),
    ("task: body orientation", r"OrientationTask as .*Task>::compute$"),
    ("contact estimate", r"ContactEstimator::estimate$"),
    ("support polygons", r"ContactEstimate::support_polygon$"),
    ("stabilizer law", r"Stabilizer::update$"),
    ("walking reference", r"WalkReference as .*Reference>::sample$"),
]
print(f"steps counted: {steps}")
print(f"{'whole step':42s} {total / steps:9.0f} instructions  100.0 %")
rest = total
for label, pattern in stages:
    n, _ = find(pattern)
    if not label.startswith(" "):
        rest -= n
    print(f"{label:42s} {n / steps:9.0f} instructions  {100 * n / total:5.1f} %")
label = "everything else (checks, stack, command...)"
print(f"{label:42s} {rest / steps:9.0f} instructions  {100 * rest / total:5.1f} %")
PY
