"""The Python snippets in docs/*.md and README.md run as written (each file in order)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
BLOCK = re.compile(r"```python\n(.*?)```", re.S)
PAGES = [
    p
    for p in sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
    if BLOCK.search(p.read_text(encoding="utf-8"))
]


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_python_snippets_run(page, tmp_path, monkeypatch):
    blocks = BLOCK.findall(page.read_text(encoding="utf-8"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {}
    for code in blocks:
        exec(compile(code, f"{page.name} snippet", "exec"), namespace)  # noqa: S102
    assert os.getcwd() == str(tmp_path)


def test_some_pages_have_snippets():
    assert len(PAGES) >= 2
