"""A fresh hostile-input campaign against the installed ``wbc`` and the ``wbc``
binary: mutated URDFs and configs, hostile step inputs, scenario files, CLI
flags, threads and killed runs. Prints the table of the README.

    python campaign/hostile_inputs.py [WBC_BINARY]

Each attempt is one of: accepted and correct, refused with a clear error (a
``wbc.Error`` or ``TypeError`` naming the problem, or exit code 2/3 with a
message), silent wrong (accepted but a NaN, a command outside the limits, an
inconsistent model), crash (any other exception, a signal, a hang) or data lost
(a killed log whose recovery gives back fewer messages than its complete
chunks hold, or none).
"""

from __future__ import annotations

import collections
import contextlib
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import wbc

ROOT = Path(__file__).resolve().parents[1]
URDF = (ROOT / "models" / "hoap3.urdf").read_text()
TOML = (ROOT / "models" / "hoap3.toml").read_text()
FORCES = np.full(8, 10.8)
HOSTILE = ["1e308", "-1e308", "1e-320", "nan", "inf", "-inf", "0", "-1", "1e999", "", "0.5", "10"]
HOSTILE_F = [0.0, -0.0, 1e308, -1e308, 1e-320, 1e6, 100.0, -100.0, np.nan, np.inf, -np.inf]
TALLY: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
rng = random.Random(13)


def mutate(text: str) -> str:
    """A number replaced, a span removed or repeated, nesting deepened, or a cut."""
    at = rng.randrange(len(text))
    kind = rng.randrange(5)
    if kind == 0:
        numbers = list(re.finditer(r"-?\d+(\.\d+)?(e-?\d+)?", text))
        m = rng.choice(numbers)
        return text[: m.start()] + rng.choice(HOSTILE) + text[m.end() :]
    if kind == 1:
        return text[:at] + text[at + rng.randrange(1, 64) :]
    if kind == 2:
        span = text[at : at + rng.randrange(1, 64)]
        return text[:at] + span * rng.randrange(2, 6) + text[at:]
    if kind == 3:
        depth = rng.choice([10, 100, 20000])
        return text[:at] + "<a>" * depth + "</a>" * depth + text[at:]
    return text[:at]


def inside(model: wbc.Model, cmd: np.ndarray) -> bool:
    lo, hi = model.lower_limits, model.upper_limits
    return bool(np.all(np.isfinite(cmd)) and np.all(cmd >= lo) and np.all(cmd <= hi))


def attempt(area: str, fn) -> None:
    """Runs one attempt; `fn` returns "ok" or "silent wrong"."""
    try:
        TALLY[area][fn()] += 1
    except (wbc.Error, TypeError) as e:
        TALLY[area]["clear error" if str(e) else "silent wrong"] += 1
    except Exception as e:  # noqa: BLE001 - any other exception is a crash of the API
        print(f"{area}: crash: {type(e).__name__}: {e}", file=sys.stderr)
        TALLY[area]["crash"] += 1


def steps(model: wbc.Model, config: wbc.ControllerConfig) -> str:
    ctrl = wbc.Controller(model, config)
    q = 0.5 * (model.lower_limits + model.upper_limits)
    q[~np.isfinite(q)] = 0.0
    for k in range(3):
        q = ctrl.step(q, FORCES, k * 1e-3)
        if not inside(model, q):
            return "silent wrong"
    return "ok"


def urdfs(n: int) -> None:
    config = wbc.ControllerConfig.from_toml_string(TOML)

    def one(text: str) -> str:
        model = wbc.Model.from_urdf_string(text)
        consistent = np.isfinite(model.total_mass) and np.all(
            model.lower_limits <= model.upper_limits
        )
        return steps(model, config) if consistent else "silent wrong"

    for _ in range(n):
        text = URDF
        for _ in range(rng.randrange(1, 4)):
            text = mutate(text)
        attempt("mutated URDFs", lambda text=text: one(text))


def configs(n: int, model: wbc.Model) -> None:
    for _ in range(n):
        text = TOML
        for _ in range(rng.randrange(1, 4)):
            text = mutate(text)
        attempt(
            "mutated configs",
            lambda text=text: steps(model, wbc.ControllerConfig.from_toml_string(text)),
        )


def step_inputs(n: int, model: wbc.Model) -> None:
    ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml_string(TOML))
    base = 0.5 * (model.lower_limits + model.upper_limits)

    def one() -> str:
        q = base.copy()
        for i in rng.sample(range(model.nq), rng.randrange(0, 4)):
            q[i] = rng.choice(HOSTILE_F + [rng.uniform(-10, 10)])
        f = FORCES.copy()
        for i in rng.sample(range(8), rng.randrange(0, 3)):
            f[i] = rng.choice(HOSTILE_F)
        t = rng.choice([0.0, 1.0, 1e300, np.nan, True])
        shape = rng.randrange(6)
        args = {0: (q[:-1], f), 1: (q, f[:7]), 2: (list(q) + [True], f)}.get(shape, (q, f))
        held = ctrl.command
        try:
            cmd = ctrl.step(args[0], args[1], t)
        except (wbc.StepError, TypeError):
            same = (held is None and ctrl.command is None) or np.array_equal(held, ctrl.command)
            if not same:
                return "silent wrong"
            raise
        return "ok" if inside(model, cmd) else "silent wrong"

    for _ in range(n):
        attempt("step inputs", one)


def threads(model: wbc.Model) -> None:
    ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml_string(TOML))
    q0 = 0.5 * (model.lower_limits + model.upper_limits)
    results: list[str] = []

    def worker() -> None:
        q = q0.copy()
        for k in range(300):
            q = ctrl.step(q, FORCES, k * 1e-3)
            results.append("ok" if inside(model, q) else "silent wrong")

    pool = [threading.Thread(target=worker) for _ in range(8)]
    for w in pool:
        w.start()
    for w in pool:
        w.join()
    TALLY["threads (8 on one controller)"].update(results)


def run_cli(args: list[str], timeout: float = 60.0) -> subprocess.CompletedProcess | None:
    try:
        return subprocess.run(args, check=False, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None


def cli_outcome(area: str, p: subprocess.CompletedProcess | None) -> None:
    if p is None or p.returncode < 0 or p.returncode == 101 or "panicked" in p.stderr:
        TALLY[area]["crash"] += 1
    elif p.returncode in (2, 3):
        TALLY[area]["clear error" if "error" in p.stderr else "silent wrong"] += 1
    elif p.returncode in (0, 1):
        TALLY[area]["ok"] += 1
    else:
        TALLY[area]["clear error" if p.stderr.strip() else "silent wrong"] += 1


def scenarios(binary: str, n: int, tmp: Path) -> None:
    base = (
        f'name = "s"\nduration = 0.2\nmodel = "{ROOT / "models" / "hoap3.urdf"}"\n'
        f'config = "{ROOT / "models" / "hoap3.toml"}"\nstabilizer = true\n'
        '[reference]\nkind = "walk"\nperiod = 2.0\nstart_ramp = 0.1\n'
        "[disturbances]\nground_tilt_deg = [0.0, 1.0]\ntilt_ramp = 0.1\n"
        "sensor_noise = { std_n = 0.3, seed = 7 }\n"
    )
    for k in range(n):
        text = mutate(base) if k else ""
        file = tmp / f"s{k}.toml"
        file.write_text(text)
        cli_outcome("scenario files", run_cli([binary, "run", str(file), "-o", str(tmp / "out")]))


def flags(binary: str, tmp: Path) -> None:
    scenario = ROOT / "scenarios" / "slope_on.toml"
    tries = [
        ["run", str(scenario), "-j", "65535", "-o", str(tmp / "j")],
        ["run", str(scenario), "-j", "0"],
        ["run", str(scenario), "-j", "-3"],
        ["run", "/nonexistent.toml"],
        ["bench", "--duration", "-1s"],
        ["bench", "--duration", "1e999s"],
        ["model", "/dev/null"],
        ["model", str(ROOT / "models" / "hoap3.toml")],
        ["log", "recover", str(scenario), str(tmp / "x.mcap")],
        ["log", "recover", str(tmp / "x.mcap"), str(tmp / "x.mcap")],
        ["--bogus"],
    ]
    for args in tries:
        cli_outcome("CLI flags", run_cli([binary, *args], timeout=300))


def killed_runs(binary: str, n: int, tmp: Path) -> None:
    from mcap.exceptions import EndOfFile
    from mcap.reader import NonSeekingReader, make_reader

    for k in range(n):
        log = tmp / f"killed{k}.mcap"
        p = subprocess.Popen(
            [binary, "bench", "--duration", "30s", "--json", "--mcap", str(log)],
            stdout=subprocess.DEVNULL,
        )
        time.sleep(1.0 + 0.3 * k)
        p.send_signal(signal.SIGKILL)
        p.wait()
        lenient = 0
        # The reader the docs name: it yields every complete chunk, then raises at the cut.
        with open(log, "rb") as f, contextlib.suppress(EndOfFile):
            for _ in NonSeekingReader(f).iter_messages(log_time_order=False):
                lenient += 1
        out = tmp / f"recovered{k}.mcap"
        r = run_cli([binary, "log", "recover", str(log), str(out)])
        with open(out, "rb") as f:
            reader = make_reader(f)
            stats = reader.get_summary().statistics
            recovered = sum(1 for _ in reader.iter_messages())
        # Every message of the complete chunks in the killed file, and some at all.
        ok = r is not None and r.returncode == 0 and recovered == lenient == stats.message_count
        TALLY["killed runs (SIGKILL)"]["ok" if ok and recovered > 0 else "data lost"] += 1


def main() -> None:
    binary = sys.argv[1] if len(sys.argv) > 1 else shutil.which("wbc") or "target/release/wbc"
    model = wbc.Model.from_urdf_string(URDF)
    urdfs(400)
    configs(400, model)
    step_inputs(1500, model)
    threads(model)
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        scenarios(binary, 80, tmp)
        flags(binary, tmp)
        killed_runs(binary, 5, tmp)
    cols = ["ok", "clear error", "silent wrong", "crash", "data lost"]
    print("| area | tried | accepted, correct | clear error | silent wrong | crash | data lost |")
    print("|---|---|---|---|---|---|---|")
    total = collections.Counter()
    for area, c in TALLY.items():
        total.update(c)
        print(f"| {area} | {sum(c.values())} | " + " | ".join(str(c[k]) for k in cols) + " |")
    print(f"| all | {sum(total.values())} | " + " | ".join(str(total[k]) for k in cols) + " |")


if __name__ == "__main__":
    main()
