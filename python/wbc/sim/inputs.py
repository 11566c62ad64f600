"""The run's input files, checked before simulating: one line per error.

A URDF or controller TOML that the controller refuses becomes a :class:`BadInput`
whose message names the file, the line and the field, e.g.
``config robot.toml:12: field `gains.com`: must be in [0, 1]``, the form the ``wbc``
binary uses.
"""

from __future__ import annotations

import fnmatch
import re
from pathlib import Path
from typing import Any

_PARSE = re.compile(r"^(?P<origin>.*), line (?P<line>\d+): (?P<message>.*)$", re.DOTALL)
_FIELD = re.compile(r"^config field '(?P<field>[^']+)': (?P<message>.*)$", re.DOTALL)
_NAMED = re.compile(r"`(?P<field>[A-Za-z0-9_.]+)`")
# A header's name is a key: no commas and no number first, unlike the row of a
# multi-line array (`  ["L_EB", "L_WR"],` or `[0.05, -0.02]`).
_TABLE = re.compile(r"^\s*\[\[?\s*(?P<name>[A-Za-z_\"'][^\],]*?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^\s*(?P<key>[A-Za-z0-9_.\"'-]+)\s*=")
_ELEMENT = re.compile(r"^(?P<kind>joint|link) '(?P<name>[^']+)'")
_XML_LINE = re.compile(r"\bLine: (?P<line>\d+)")


class BadInput(Exception):
    """An input file the run cannot use; ``str()`` is the one-line message."""


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _statements(text: str, indexed: bool) -> tuple[list[tuple[int, str]], list[tuple[int, str]]]:
    """``(line, dotted key)`` of the ``key = value`` statements and of the table
    headers; ``indexed`` as for :func:`toml_key_lines`."""
    table: list[str] = []
    keys: list[tuple[int, str]] = []
    headers: list[tuple[int, str]] = []
    counts: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        header = _TABLE.match(line)
        if header:
            table = [p.strip().strip("\"'") for p in header["name"].split(".")]
            if indexed and line.lstrip().startswith("[["):
                name = ".".join(table)
                counts[name] = counts.get(name, -1) + 1
                table[-1] += f"[{counts[name]}]"
                headers.append((number, name))
            headers.append((number, ".".join(table)))
            continue
        key = _KEY.match(line)
        if key:
            parts = [p.strip().strip("\"'") for p in key["key"].split(".")]
            keys.append((number, ".".join(table + parts)))
    return keys, headers


def toml_key_lines(text: str, indexed: bool = False) -> list[tuple[int, str]]:
    """``(line, dotted key)`` of every ``key = value`` statement of a TOML document.

    Enough for hand-written files: one statement per line, tables by ``[header]``.
    ``indexed``: the tables of an array (``[[servos]]``) are numbered from 0 in
    the keys (``servos[1].kp``).
    """
    return _statements(text, indexed)[0]


_STEP = re.compile(r"\[(?P<index>\d+)\]|\.?(?P<key>[A-Za-z0-9_-]+|\"[^\"]*\"|'[^']*')")


def _steps(path: str) -> list[int | str] | None:
    """``[0].frame`` as ``[0, "frame"]``; ``None`` if it does not read so."""
    steps: list[int | str] = []
    at = 0
    while at < len(path):
        m = _STEP.match(path, at)
        if m is None or m.end() == at:
            return None
        steps.append(int(m["index"]) if m["index"] is not None else m["key"].strip("\"'"))
        at = m.end()
    return steps


def _skip_space(text: str, i: int) -> int:
    """The offset of the next character of a value, past blanks, line ends and comments."""
    while i < len(text):
        if text[i] in " \t\r\n,":
            i += 1
        elif text[i] == "#":
            end = text.find("\n", i)
            i = len(text) if end < 0 else end
        else:
            break
    return i


def _skip_value(text: str, i: int) -> int:
    """The offset just past the TOML value that starts at ``i``."""
    if text.startswith(('"""', "'''"), i):
        end = text.find(text[i : i + 3], i + 3)
        return len(text) if end < 0 else end + 3
    if text[i] in "\"'":
        j = i + 1
        while j < len(text) and text[j] != text[i] and text[j] != "\n":
            j += 2 if text[i] == '"' and text[j] == "\\" else 1
        return j + 1
    if text[i] in "[{":
        close = "]" if text[i] == "[" else "}"
        j = _skip_space(text, i + 1)
        while j < len(text) and text[j] != close:
            if text[i] == "{":
                j = _skip_value(text, j)  # the key
                j = _skip_space(text, j)
                if j < len(text) and text[j] == "=":
                    j = _skip_space(text, j + 1)
            if j < len(text) and text[j] != close:
                j = _skip_value(text, j)
            j = _skip_space(text, j)
        return j + 1
    j = i
    while j < len(text) and text[j] not in ",]}\n#= \t":
        j += 1
    return max(j, i + 1)


def _find_in_value(text: str, i: int, steps: list[int | str]) -> int | None:
    """The offset of the element or key ``steps`` leads to inside the value at ``i``
    (an array's element by index, an inline table's key by name)."""
    if not steps:
        return i
    step, rest = steps[0], steps[1:]
    if i >= len(text):
        return None
    if isinstance(step, int) and text[i] == "[":
        j = _skip_space(text, i + 1)
        for _ in range(step):
            if j >= len(text) or text[j] == "]":
                return None
            j = _skip_space(text, _skip_value(text, j))
        if j >= len(text) or text[j] == "]":
            return None
        return _find_in_value(text, j, rest)
    if isinstance(step, str) and text[i] == "{":
        j = _skip_space(text, i + 1)
        while j < len(text) and text[j] != "}":
            start = j
            j = _skip_value(text, j)
            key = text[start:j].strip().strip("\"'")
            j = _skip_space(text, j)
            if j < len(text) and text[j] == "=":
                j = _skip_space(text, j + 1)
            if key == step:
                return start if not rest else _find_in_value(text, j, rest)
            j = _skip_space(text, _skip_value(text, j))
        return None
    return None


def _line_inside(text: str, line: int, rest: str) -> int | None:
    """The line of ``rest`` (``[0].frame``) inside the value set on ``line``."""
    steps = _steps(rest)
    starts = [0]
    for piece in text.splitlines(keepends=True):
        starts.append(starts[-1] + len(piece))
    if steps is None or line > len(starts) - 1:
        return None
    begin = starts[line - 1]
    equals = text.find("=", begin)
    if equals < 0:
        return None
    at = _find_in_value(text, _skip_space(text, equals + 1), steps)
    return None if at is None else text.count("\n", 0, at) + 1


def toml_field_line(text: str, field: str, indexed: bool = False) -> int | None:
    """The line of the statement that sets ``field`` (dotted, ``*`` allowed), if any;
    ``indexed`` as for :func:`toml_key_lines`, and then a field that no statement
    sets is found at the header of its closest table (a key left out). A field
    inside an inline value is found at its own line: ``stack[1].tasks[0].gain``
    in ``tasks = [{ kind = "com", gain = 3.0 }]`` of the second ``[[stack]]``."""
    found, headers = _statement_line(text, field, indexed)
    if found is not None:
        line, statement = found
        return line if line is not None else statement
    if indexed:
        tables = {key: number for number, key in reversed(headers)}
        parts = field.split(".")
        for k in range(len(parts), 0, -1):
            table = ".".join(parts[:k])
            # An index past the array's tables: the array's first header.
            for name in (table, re.sub(r"\[\d+\]$", "", table)):
                if name in tables:
                    return tables[name]
    return None


def toml_line_field(text: str, line: int, indexed: bool = False) -> str | None:
    """The dotted key set on ``line`` (or the closest statement above it), if any;
    ``indexed`` as for :func:`toml_key_lines`."""
    best = None
    for number, key in toml_key_lines(text, indexed):
        if number <= line:
            best = key
    return best


def _statement_line(
    text: str, field: str, indexed: bool
) -> tuple[tuple[int | None, int] | None, list[tuple[int, str]]]:
    """The statement that sets ``field`` or the value holding it, as (the line of
    ``field`` itself inside that value, if found, and the statement's line), with
    the file's table headers; ``None`` for no such statement."""
    keys, headers = _statements(text, indexed)
    # An index's brackets are themselves, not a set of characters.
    pattern = field.replace("[", "[[]")
    for number, key in keys:
        if fnmatch.fnmatchcase(key, pattern):
            return (number, number), headers
        if field.startswith((key + ".", key + "[")):
            return (_line_inside(text, number, field[len(key) :]), number), headers
    return None, headers


def _set_line(text: str, field: str) -> int | None:
    """The line where the file sets ``field`` (``stack[1].tasks[0].gain``,
    ``frames.extra[0].parent``), ``None`` when the file leaves it to its default:
    no table's header stands for a key the file does not write."""
    found, _ = _statement_line(text, field, True)
    return None if found is None else found[0]


def config_error_message(path: Path, error: Exception) -> str:
    """The one-line form of a ``wbc.ConfigError`` raised for the file ``path``."""
    message = _one_line(str(error))
    try:
        text = path.read_text()
    except OSError:
        return f"config {path}: {message}"
    parse = _PARSE.match(message)
    if parse:
        line = int(parse["line"])
        named = _NAMED.search(parse["message"])
        field = toml_line_field(text, line, indexed=True)
        if named is None and field is not None:
            return f"config {path}:{line}: field `{field}`: {parse['message']}"
        return f"config {path}:{line}: {parse['message']}"
    invalid = _FIELD.match(message)
    if invalid:
        field = invalid["field"]
        line = _set_line(text, field)
        where = f"{path}:{line}" if line is not None else f"{path} (default value)"
        return f"config {where}: field `{field}`: {invalid['message']}"
    return f"config {path}: {message}"


def model_error_message(path: Path, error: Exception) -> str:
    """The one-line form of a ``wbc.ModelError`` (or a MuJoCo error) for the URDF ``path``."""
    message = _one_line(str(error))
    xml = _XML_LINE.search(message)
    if xml is not None:
        return f"model {path}:{xml['line']}: {message}"
    element = _ELEMENT.match(message)
    if element is not None:
        try:
            lines = path.read_text().splitlines()
        except OSError:
            lines = []
        tag = re.compile(
            rf"<{element['kind']}\b[^>]*\bname\s*=\s*[\"']{re.escape(element['name'])}[\"']"
        )
        for number, line in enumerate(lines, start=1):
            if tag.search(line):
                return f"model {path}:{number}: {message}"
    return f"model {path}: {message}"


def load(urdf: Path, config: Path) -> tuple[Any, Any]:
    """The model and the controller configuration, checked against each other.

    Raises:
        BadInput: a file is missing, unreadable or refused; the message is one line.
    """
    import wbc

    for path, what in ((urdf, "model"), (config, "config")):
        if not path.is_file():
            raise BadInput(f"{what} {path}: no such file")
    try:
        model = wbc.Model.from_urdf(str(urdf))
    except ValueError as e:
        raise BadInput(model_error_message(urdf, e)) from None
    try:
        cfg = wbc.ControllerConfig.from_toml(str(config))
        wbc.Controller(model, cfg)
    except ValueError as e:
        raise BadInput(config_error_message(config, e)) from None
    return model, cfg
