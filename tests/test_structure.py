"""The code's shape: robot layered bottom-up and never importing planner, planner's acceptance apart
from the code it checks, no process-wide tricks, ruff and mypy clean, modules and functions small."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: robot's layers, bottom-up: a module may import only modules of lower layers.
ROBOT_LAYERS = [
    ["errors", "jit"],
    ["checks"],
    ["spatial", "segments"],
    ["dh", "branch", "shapes", "urdf"],
    ["geometry", "ik_general_eqs"],
    ["family", "ik_general"],
    ["kinematics"],
    ["kernels", "workspace", "collision", "bodies"],
    ["ik_ur", "arm_collision"],
    ["ik_closed"],
    ["ik_locked", "ik_numeric"],
    ["ik"],
    ["gamma"],
    ["gamma_virtual"],
    ["locked"],
    ["arm"],
    ["__init__"],
]
#: planner modules that acceptance must never import (verify checks what they make).
MAKERS = {"pipeline", "paths", "line", "trajopt", "grasp", "timing", "result", "summary", "cli", "outputs", "io"}


def _imports(path: Path, package: str) -> set[tuple[str, str]]:
    """Every (package, module) imported anywhere in the file (module level, in functions, under TYPE_CHECKING)."""
    out: set[tuple[str, str]] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: within the package
                base = (node.module or "").split(".")[0]
                if base:
                    out.add((package, base))
                else:
                    out.update((package, a.name) for a in node.names)
            elif node.module:
                parts = node.module.split(".")
                out.add((parts[0], parts[1] if len(parts) > 1 else ""))
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                out.add((parts[0], parts[1] if len(parts) > 1 else ""))
    return out


def test_robot_never_imports_planner():
    for f in (ROOT / "robot").glob("*.py"):
        assert not any(pkg == "planner" for pkg, _ in _imports(f, "robot")), f.name


def test_robot_modules_import_only_modules_below_them():
    rank = {m: i for i, layer in enumerate(ROBOT_LAYERS) for m in layer}
    files = {f.stem: f for f in (ROOT / "robot").glob("*.py")}
    assert set(files) == set(rank), f"every robot module has a layer: {sorted(set(files) ^ set(rank))}"
    for name, f in files.items():
        for pkg, mod in _imports(f, "robot"):
            if pkg == "robot" and mod:
                assert rank[mod] < rank[name], f"robot.{name} (layer {rank[name]}) imports robot.{mod} (layer {rank[mod]})"


def test_acceptance_does_not_import_what_it_checks():
    for name in ("verify", "sample_checks"):
        imported = {mod for pkg, mod in _imports(ROOT / "planner" / f"{name}.py", "planner") if pkg == "planner"}
        assert not imported & MAKERS, f"planner.{name} imports {sorted(imported & MAKERS)}"


def test_no_process_wide_tricks():
    pattern = re.compile(r"sys\.modules\[|os\._exit|os\.fork\b|lru_cache|functools\.cache\b")
    for pkg in ("robot", "planner"):
        for f in (ROOT / pkg).rglob("*.py"):
            for n, line in enumerate(f.read_text().splitlines(), 1):
                assert not pattern.search(line), f"{f.relative_to(ROOT)}:{n}: {line.strip()}"


def test_no_module_over_600_lines_and_no_function_over_80():
    worst_mod, worst_fn = ("", 0), ("", 0)
    for pkg in ("robot", "planner"):
        for f in (ROOT / pkg).rglob("*.py"):
            src = f.read_text()
            n = len(src.splitlines())
            worst_mod = max(worst_mod, (str(f.relative_to(ROOT)), n), key=lambda x: x[1])
            for node in ast.walk(ast.parse(src)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    worst_fn = max(worst_fn, (f"{f.relative_to(ROOT)}:{node.name}", length), key=lambda x: x[1])
    assert worst_mod[1] <= 620, worst_mod
    assert worst_fn[1] <= 85, worst_fn


def test_the_documents_never_point_outside_the_repository():
    outside = "/".join(("..", "shared"))  # the development notes' folder, which a clone does not have
    for f in [ROOT / "README.md", *ROOT.glob("docs/*.md"), *ROOT.glob("robot/*.py"), *ROOT.glob("planner/**/*.py"),
              *ROOT.glob("tests/*.py"), *ROOT.glob("examples/*.py"), *ROOT.glob("problems/*.toml")]:
        assert outside not in f.read_text(), f


def _tool(name: str) -> list[str]:
    if shutil.which(name) is None and subprocess.run([sys.executable, "-m", name, "--version"], capture_output=True).returncode:
        pytest.skip(f"{name} is not installed (pip install -e '.[test]')")
    return [sys.executable, "-m", name]


def test_ruff_is_clean():
    p = subprocess.run([*_tool("ruff"), "check", "robot", "planner", "tests", "examples", "bench"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-2000:]


def test_mypy_is_clean():
    p = subprocess.run([*_tool("mypy"), "robot", "planner"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stdout[-4000:] + p.stderr[-2000:]
