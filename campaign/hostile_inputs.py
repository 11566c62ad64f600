"""A fresh hostile-input campaign against the installed ``wbc`` and the ``wbc``
binary: mutated URDFs and configs, hostile step inputs, scenario files, CLI
flags, threads and killed runs. Prints the table of the README.

    cargo build -p wbc-cli
    python campaign/hostile_inputs.py [WBC_BINARY]    # target/debug/wbc

Each attempt is one of: accepted and correct, refused with a clear error (a
``wbc.Error`` or ``TypeError`` naming the problem, or exit code 2/3 with a
message; a scenario file's exit 3 names the file and the line or the field),
unclear error (refused otherwise: another exit code, or a message that does not
name what is wrong), silent wrong (accepted but a NaN, a command outside the
limits, an inconsistent model), crash (any other exception, a signal, a hang)
or data lost (a killed log whose recovery gives back fewer messages than its
complete chunks hold, or none).

The scenario files attack every field of both forms of docs/scenarios.md
(``model`` + ``config``, and ``robot`` with ``title``, a named ``stabilizer``,
``[solver]`` and ``disturbances.slope``): each with hostile values, removed,
repeated and beside an unknown key; the forms mixed; then random mutations.
A random mutation that cannot apply to the text (no number left to replace,
nothing left to cut) is counted and another is drawn; the count is printed.
"""

from __future__ import annotations

import collections
import contextlib
import json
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
MUTATIONS = ["number replaced", "span removed", "span repeated", "nesting", "cut"]
# Mutations drawn but not applicable to the text at hand (another was drawn).
SKIPPED: collections.Counter = collections.Counter()


def mutate(text: str) -> str:
    """A number replaced, a span removed or repeated, nesting deepened, or a cut.

    A mutation that cannot apply to the text (no number left to replace; nothing
    left to remove, repeat or cut) is counted in SKIPPED and another is drawn.
    """
    at = rng.randrange(len(text)) if text else 0
    while True:
        kind = rng.randrange(5)
        numbers = list(re.finditer(r"-?\d+(\.\d+)?(e-?\d+)?", text)) if kind == 0 else []
        if (kind == 0 and numbers) or kind == 3 or (kind in (1, 2, 4) and text):
            break
        SKIPPED[MUTATIONS[kind]] += 1
    if kind == 0:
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


MODELS = ROOT / "models"
# The two forms of a scenario (docs/scenarios.md): a URDF and a config, with every
# table and disturbance the reduced plant runs; a robot description, with a title,
# a named stabilizer, a sine and [solver]; and that with a slope, which `wbc run`
# refuses after the checks, naming it (only the slope's fields are attacked there).
SCENARIO_FILES = (
    'name = "s"\ntitle = "files"\nduration = 0.2\n'
    f'model = "{MODELS / "hoap3.urdf"}"\nconfig = "{MODELS / "hoap3.toml"}"\n'
    "stabilizer = true\n"
    '[reference]\nkind = "walk"\nstep_length = 0.03\nstep_height = 0.02\nperiod = 2.0\n'
    "double_support = 0.5\nstart_ramp = 2.0\ncom_sway = 1.0\ncom_drop = 0.01\n"
    "[gains]\nrelative_feet_pose = 0.5\ncom = 0.05\nbody_orientation = 0.5\njoint_limits = 0.5\n"
    "[solver]\nfeedforward = true\n"
    "[disturbances]\ncom_offset = [0.005, 0.0, 0.0]\n"
    'payload = { mass = 0.5, position = [0.0, 0.0, -0.05], link = "R_HAND" }\n'
    "ground_tilt_deg = [0.0, 1.0]\ntilt_start = 0.05\ntilt_ramp = 0.1\n"
    "sensor_noise = { std_n = 0.3, seed = 7 }\n"
)
SCENARIO_ROBOT = (
    'name = "r"\ntitle = "robot"\nduration = 0.2\n'
    f'robot = "{MODELS / "hoap3.robot.toml"}"\nstabilizer = "paper"\n'
    '[reference]\nkind = "sine"\namplitude = 0.01\nperiod = 1.5\ngrowth = 0.01\n'
    "[solver]\nfeedforward = false\n"
)
SLOPE = "[disturbances]\nslope = { deg = 5.0, start_x = 0.3 }\n"
# Each form, and the prefix of the fields attacked in it ("" for all).
SCENARIO_BASES = {
    "files": (SCENARIO_FILES, ""),
    "robot": (SCENARIO_ROBOT, ""),
    "slope": (SCENARIO_ROBOT + SLOPE, "disturbances.slope."),
}
# Values put in place of a field's: numbers, other types, paths and names.
WRONG_TYPES = ['"x"', "true", "[]", "{}", "[1.0, 2.0, 3.0, 4.0]", "{ a = 1 }"]
PATHS = [
    '"/nonexistent.toml"',
    '""',
    f'"{MODELS}"',
    f'"{MODELS / "hoap3.urdf"}"',
    f'"{MODELS / "hoap3.toml"}"',
    f'"{MODELS / "hoap3.robot.toml"}"',
    f'"{MODELS / "g1.robot.toml"}"',
    '"/dev/null"',
]
VALUES = {
    "number": [*HOSTILE, "-0.0", "1e6", "45.0", "0.2", "2", *WRONG_TYPES],
    "bool": ["false", "0", '"true"', *WRONG_TYPES[2:]],
    "path": [*PATHS, "1", "[]"],
    "string": ['""', '"../up"', '"a/b"', '"."', '"é"', '"' + "x" * 5000 + '"', "1", "[]"],
    "stabilizer": ['"on"', '"off"', '"paper"', '"printed"', '"ON"', "1", "[]", '""'],
    "kind": ['"stance"', '"sine"', '"walk"', '"jump"', '""', "1", "[]"],
    "link": ['"WAIST"', '"NO_SUCH_LINK"', '""', "1", "[]"],
    "array": ["[0.0]", "[0.0, 0.0, 0.0, 0.0]", '["a", 0.0, 0.0]', "[nan, 0.0, 0.0]", "1", "{}"],
}
# Each field of the two forms (dotted: table, inline table, key) and the values it gets.
SCENARIO_FIELDS = [
    ("name", "string"),
    ("title", "string"),
    ("duration", "number"),
    ("model", "path"),
    ("config", "path"),
    ("robot", "path"),
    ("stabilizer", "stabilizer"),
    ("reference.kind", "kind"),
    ("reference.step_length", "number"),
    ("reference.step_height", "number"),
    ("reference.period", "number"),
    ("reference.double_support", "number"),
    ("reference.start_ramp", "number"),
    ("reference.com_sway", "number"),
    ("reference.com_drop", "number"),
    ("reference.amplitude", "number"),
    ("reference.growth", "number"),
    ("gains.relative_feet_pose", "number"),
    ("gains.com", "number"),
    ("gains.body_orientation", "number"),
    ("gains.joint_limits", "number"),
    ("solver.feedforward", "bool"),
    ("disturbances.com_offset", "array"),
    ("disturbances.payload.mass", "number"),
    ("disturbances.payload.position", "array"),
    ("disturbances.payload.link", "link"),
    ("disturbances.ground_tilt_deg", "array"),
    ("disturbances.tilt_start", "number"),
    ("disturbances.tilt_ramp", "number"),
    ("disturbances.sensor_noise.std_n", "number"),
    ("disturbances.sensor_noise.seed", "number"),
    ("disturbances.slope.deg", "number"),
    ("disturbances.slope.start_x", "number"),
]
VALUE = r'(\[[^\]\n]*\]|\{[^}\n]*\}|"[^"\n]*"|[^,}\n]*)'


def field_span(text: str, field: str) -> re.Match | None:
    """Where `field` (dotted: table, inline table, key) is written in `text`."""
    parts = field.split(".")
    table = parts[0] if len(parts) > 1 else None
    lo, hi = 0, len(text)
    if table is None:  # a top-level key: before the first table
        first = re.search(r"^\[", text, re.MULTILINE)
        hi = first.start() if first else hi
    else:
        head = re.search(rf"^\[{table}\]\n", text, re.MULTILINE)
        if head is None:
            return None
        lo = head.end()
        nxt = re.search(r"^\[", text[lo:], re.MULTILINE)
        hi = lo + nxt.start() if nxt else hi
    key = parts[-1]
    m = re.compile(rf"(?:^|(?<=[{{ ,]))({key}) = {VALUE}", re.MULTILINE).search(text, lo, hi)
    if m is not None and len(parts) == 3:
        inline = re.compile(rf"^{parts[1]} = \{{[^\n]*", re.MULTILINE).search(text, lo, hi)
        if inline is None or not (inline.start() <= m.start() < inline.end()):
            return None
    return m


def scenario_attacks(n_random: int) -> list[tuple[str, str, str]]:
    """(what, field, text): every field of both forms with each of its values,
    removed, repeated and beside an unknown key; the forms mixed; the empty
    file; then `n_random` random mutations of one of the forms."""
    out: list[tuple[str, str, str]] = [("empty file", "", "")]
    for form, (base, prefix) in SCENARIO_BASES.items():
        for field, kind in SCENARIO_FIELDS:
            m = field_span(base, field)
            if m is None or not field.startswith(prefix):
                continue
            for value in VALUES[kind]:
                text = base[: m.start(2)] + value + base[m.end(2) :]
                out.append((f"{form}: {field} = {value[:40]}", field, text))
            line = (base.rfind("\n", 0, m.start()) + 1, base.find("\n", m.end()) + 1)
            whole = base[line[0] : line[1]]
            if whole.startswith(m.group(1)):  # a key on its own line
                removed = base[: line[0]] + base[line[1] :]
                out.append((f"{form}: {field} removed", field, removed))
                repeated = base[: line[1]] + whole + base[line[1] :]
                out.append((f"{form}: {field} repeated", field, repeated))
            unknown = base[: m.start()] + f"{m.group(1)}x = 1, " + base[m.start() :]
            if "{" not in base[line[0] : m.start()]:
                unknown = base[: line[0]] + f"{m.group(1)}x = 1\n" + base[line[0] :]
            out.append((f"{form}: {field}x beside {field}", field + "x", unknown))
    robot_line = f'robot = "{MODELS / "hoap3.robot.toml"}"\n'
    model_line = f'model = "{MODELS / "hoap3.urdf"}"\n'
    config_line = f'config = "{MODELS / "hoap3.toml"}"\n'
    mixed = [
        ("robot and model", "model", SCENARIO_FILES.replace(config_line, robot_line + config_line)),
        (
            "robot and config",
            "config",
            SCENARIO_ROBOT.replace(robot_line, robot_line + config_line),
        ),
        ("model without config", "config", SCENARIO_FILES.replace(config_line, "")),
        ("config without model", "model", SCENARIO_FILES.replace(model_line, "")),
        ("no robot, model or config", "robot", SCENARIO_ROBOT.replace(robot_line, "")),
        (
            "slope in the files form",
            "disturbances.slope",
            SCENARIO_FILES + "slope = { deg = 5.0, start_x = 0.3 }\n",
        ),
        (
            "slope with no start_x",
            "disturbances.slope.start_x",
            SCENARIO_ROBOT + SLOPE.replace(", start_x = 0.3", ""),
        ),
        (
            "slope in [disturbances] twice",
            "disturbances",
            SCENARIO_ROBOT + SLOPE + SLOPE,
        ),
        (
            "[solver] unknown key",
            "solver.damping",
            SCENARIO_ROBOT.replace("feedforward = false\n", "feedforward = false\ndamping = 1.0\n"),
        ),
        (
            "walk from the robot's [sim.walk]",
            "",
            SCENARIO_ROBOT.replace(
                'kind = "sine"\namplitude = 0.01\nperiod = 1.5\ngrowth = 0.01\n', 'kind = "walk"\n'
            ),
        ),
        ("[solver] twice", "solver", SCENARIO_ROBOT + "[solver]\nfeedforward = true\n"),
        (
            "walk parameter on a sine",
            "reference.com_sway",
            SCENARIO_ROBOT.replace("growth = 0.01\n", "growth = 0.01\ncom_sway = 1.0\n"),
        ),
    ]
    out += [(f"mixed: {what}", field, text) for what, field, text in mixed]
    for _ in range(n_random):
        form = rng.choice(list(SCENARIO_BASES))
        text = SCENARIO_BASES[form][0]
        for _ in range(rng.randrange(1, 4)):
            text = mutate(text)
        out.append((f"{form}: random mutation", "", text))
    return out


def scenario_outcome(file: Path, out: Path, p: subprocess.CompletedProcess | None) -> str:
    """ "ok": it ran (exit 0, or 1 for a fall), its summary written with finite
    figures. "clear error": exit 3, one message that names the scenario file and
    what in it is wrong: the line (a TOML error, a value) or the field (a
    ``field `...```, or the model, config or robot file it names and why).
    "unclear error": any other refusal (another exit code, or nothing named)."""
    if p is None or p.returncode < 0 or p.returncode == 101 or "panicked" in p.stderr:
        return "crash"
    if p.returncode in (0, 1):
        summaries = list(out.glob("*/summary.json"))
        if len(summaries) != 1:
            return "silent wrong"
        summary = json.loads(summaries[0].read_text())
        numbers = [v for v in summary.values() if isinstance(v, float)]
        return "ok" if all(np.isfinite(numbers)) else "silent wrong"
    named = f"wbc: error: scenario {file}"
    rest = p.stderr.strip().removeprefix(named)
    what = re.match(r"(:\d+(:\d+)?: |: field `[\w.]+`: |: (model|config|robot) /)", rest)
    single = len(p.stderr.strip().splitlines()) == 1
    return "clear error" if p.returncode == 3 and what and single else "unclear error"


def scenarios(binary: str, n: int, tmp: Path) -> None:
    attacks = scenario_attacks(n)
    attacked = {field for _, field, _ in attacks}
    missed = [f for f, _ in SCENARIO_FIELDS if f not in attacked]
    if missed:
        raise SystemExit(f"scenario fields not attacked: {missed}")
    for k, (what, _, text) in enumerate(attacks):
        file = tmp / f"s{k}.toml"
        file.write_text(text)
        out = tmp / f"out{k}"
        p = run_cli([binary, "run", str(file), "-o", str(out)])
        outcome = scenario_outcome(file, out, p)
        shutil.rmtree(out, ignore_errors=True)
        if outcome not in ("ok", "clear error"):
            shown = p.stderr.strip()[:300] if p else "timeout"
            code = p.returncode if p else None
            print(f"scenario files: {outcome}: {what}: exit {code}: {shown}", file=sys.stderr)
        TALLY["scenario files"][outcome] += 1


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
    cols = ["ok", "clear error", "unclear error", "silent wrong", "crash", "data lost"]
    print(
        "| area | tried | accepted, correct | clear error | unclear error | silent wrong "
        "| crash | data lost |"
    )
    print("|---|---|---|---|---|---|---|---|")
    total = collections.Counter()
    for area, c in TALLY.items():
        total.update(c)
        print(f"| {area} | {sum(c.values())} | " + " | ".join(str(c[k]) for k in cols) + " |")
    print(f"| all | {sum(total.values())} | " + " | ".join(str(total[k]) for k in cols) + " |")
    skipped = ", ".join(f"{k} {v}" for k, v in sorted(SKIPPED.items())) or "none"
    print(f"\nMutations drawn that could not apply (another was drawn): {skipped}")


if __name__ == "__main__":
    main()
