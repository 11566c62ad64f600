"""The repository stands on its own: what the sources cite is in it, and the docs build."""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SOURCES = [
    *REPO.glob("crates/*/src/**/*.rs"),
    *REPO.glob("crates/*/tests/**/*.rs"),
    *REPO.glob("python/wbc/**/*.py"),
    *REPO.glob("python/wbc/**/*.pyi"),
    *REPO.glob("tests/python/*.py"),
    *REPO.glob("examples/*.py"),
    *REPO.glob("models/*.toml"),
    *REPO.glob("docs/*.md"),
    REPO / "README.md",
]
# A file name ending in .md (the only kind of design document the sources cite).
CITED = re.compile(r"(?<![\w/.-])((?:[\w.-]+/)*[\w.-]+\.md)\b")
# Files a run writes, not documents of the repository.
WRITTEN = {"comparison.md", "runs/comparison.md", "summary.md"}


def cited_documents(path: Path) -> set[str]:
    return {m.group(1) for m in CITED.finditer(path.read_text())} - WRITTEN


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(REPO)))
def test_every_cited_document_is_in_the_repository(path: Path) -> None:
    for name in cited_documents(path):
        here = [REPO / name, REPO / "docs" / name, path.parent / name]
        assert any(p.is_file() for p in here), f"{path.relative_to(REPO)} cites {name}"


def test_the_site_lists_every_page() -> None:
    nav = (REPO / "mkdocs.yml").read_text()
    pages = sorted(p.name for p in (REPO / "docs").glob("*.md"))
    assert pages == sorted(re.findall(r":\s*(\S+\.md)$", nav, flags=re.MULTILINE))


MARKDOWN_LINK = re.compile(r"\]\(([^)\s]+)\)")


@pytest.mark.parametrize(
    "page", [REPO / "README.md", *sorted(REPO.glob("docs/*.md"))], ids=lambda p: p.name
)
def test_every_relative_link_resolves_from_its_page(page: Path) -> None:
    """A link is relative to its page's folder: a page of ``docs/`` links a sibling
    by its file name alone (with the folder, it would lead into ``docs/docs/``)."""
    text = page.read_text()
    broken = []
    for m in MARKDOWN_LINK.finditer(text):
        target = m.group(1).split("#")[0]
        if not target or re.match(r"^[a-z][a-z0-9+.-]*:", target):
            continue  # an anchor of the page, or a URL
        if not (page.parent / target).exists():
            broken.append(f"{page.name}:{text[: m.start()].count(chr(10)) + 1}: {m.group(1)}")
    assert broken == []


def _stub_functions(cls: str) -> dict[str, ast.FunctionDef]:
    stub = ast.parse((REPO / "python" / "wbc" / "_wbc.pyi").read_text())
    (node,) = [n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == cls]
    return {
        f.name: f
        for f in node.body
        if isinstance(f, ast.FunctionDef)
        and not any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in f.decorator_list)
    }


def test_the_stub_has_the_controllers_signatures_and_documents_their_arguments() -> None:
    """The API site is made from the stub: each ``Controller`` method has the compiled
    one's arguments, and every argument the compiled docstring explains (`measured`
    of ``step``) the stub's docstring explains too."""
    import inspect

    import wbc

    stubbed = {k: v for k, v in _stub_functions("Controller").items() if not k.startswith("_")}
    public = {n for n in dir(wbc.Controller) if not n.startswith("_")}
    assert set(stubbed) == public
    for name in sorted(public):
        compiled = getattr(wbc.Controller, name)
        signature = getattr(compiled, "__text_signature__", None)
        if signature is None:
            continue  # a property
        runtime = [p for p in inspect.signature(compiled).parameters if p != "self"]
        stub = stubbed[name]
        assert [a.arg for a in stub.args.args if a.arg != "self"] == runtime, name
        explained = set(re.findall(r"`(\w+)`", inspect.getdoc(compiled) or ""))
        documented = set(re.findall(r"``(\w+)``", ast.get_docstring(stub) or ""))
        missing = sorted((explained & set(runtime)) - documented)
        assert missing == [], f"Controller.{name}: the stub does not explain {missing}"


def _readme_block_after(marker: str) -> str:
    text = (REPO / "README.md").read_text()
    start = text.index(marker)
    block = re.search(r"```python\n(.*?)```", text[start:], flags=re.DOTALL)
    assert block is not None
    return block.group(1)


def test_the_readmes_reading_of_a_cut_log_is_what_happens(tmp_path: Path) -> None:
    """A log cut mid-chunk (a ``kill -9``): the README's snippet keeps every message
    before the cut, those of the whole file's beginning, and stops at ``EndOfFile``."""
    import numpy as np
    import wbc
    import wbc.models
    from mcap.reader import NonSeekingReader

    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml")))
    full = tmp_path / "full.mcap"
    q = np.zeros(model.nq)
    with wbc.McapLogger(full, ctrl.joint_names, start_time=1.7e9) as log:
        for k in range(1000):
            q = ctrl.step(q, np.full(8, 15.0), k * 1e-3)
            log.log(ctrl)
    data = full.read_bytes()
    (tmp_path / "cut.mcap").write_bytes(data[: len(data) // 2])
    with full.open("rb") as f:
        whole = [
            (c.topic, m.log_time)
            for _, c, m in NonSeekingReader(f).iter_messages(log_time_order=False)
        ]
    snippet = _readme_block_after("**Logs after a crash.**")
    script = snippet + "\nimport json\nprint(json.dumps(messages))\n"
    done = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    messages = [tuple(m) for m in json.loads(done.stdout)]
    assert 0 < len(messages) < len(whole)
    assert messages == whole[: len(messages)]
