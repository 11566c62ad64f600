"""The repository stands on its own: what the sources cite is in it, and the docs build."""

from __future__ import annotations

import re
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
