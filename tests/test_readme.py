"""Every Python snippet of the README runs as written, in order, in one namespace (as a reader
pasting them one after the other would), from the repository root."""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _snippets() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)


def test_the_readme_has_snippets_for_each_api_section():
    assert len(_snippets()) >= 4


def test_every_readme_snippet_runs(capsys):
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        ns: dict = {"__name__": "readme"}
        for i, code in enumerate(_snippets()):
            try:
                exec(compile(code, f"README.md snippet {i + 1}", "exec"), ns)
            except Exception as exc:  # name the snippet that broke
                raise AssertionError(f"README snippet {i + 1} failed: {type(exc).__name__}: {exc}\n{code}") from exc
    finally:
        os.chdir(here)
    assert ns["result"].success and ns["r"].success and ns["motion"].success and ns["grasp"].success
    assert abs(ns["miss"].closest.position_error) < 1e-5
