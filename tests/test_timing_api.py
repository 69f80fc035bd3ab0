"""planner.timing as a package: its public names, plain result dicts, no process-wide tricks and no
hidden module-level solver state."""

from __future__ import annotations

import subprocess
import sys
import types

import numpy as np

import planner.timing
from planner.timing import (
    MAX_SAMPLES,
    JointPath,
    TimingOptions,
    TimingResult,
    ruckig_calculate,
    time_parameterize,
)

from .test_timing import joint_line, sine_path


def test_public_names():
    for obj in (MAX_SAMPLES, JointPath, TimingOptions, TimingResult, ruckig_calculate, time_parameterize):
        assert obj is not None
    assert set(planner.timing.__all__) >= {"time_parameterize", "TimingOptions", "TimingResult", "JointPath",
                                           "MAX_SAMPLES", "ruckig_calculate"}


def _keys(d: dict, prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        out.append(prefix + str(k))
        if isinstance(v, dict):
            out += _keys(v, prefix + str(k) + ".")
    return out


def test_to_dict_keys_have_no_spaces(arm):
    ok = time_parameterize(sine_path(amp=0.3), arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    bad = time_parameterize(joint_line(), arm.v_max, arm.a_max, arm.j_max, locked_joint=2, start_speed=5.0)
    assert ok.success and not bad.success
    for r in (ok, bad):
        d = r.to_dict()
        keys = _keys(d)
        assert all(" " not in k for k in keys), keys
        assert isinstance(d["status"], str) and isinstance(d["candidates"], dict)
    assert set(ok.to_dict()["candidates"]) <= {"lp", "ruckig", "filtered", "lp+scaled", "ruckig+scaled",
                                               "filtered+scaled"}
    assert ok.to_dict()["candidates"]


def test_ruckig_calculate_turns_errors_into_values():
    from ruckig import InputParameter, Result, Ruckig, Trajectory

    inp = InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [1.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [-1.0], [1.0], [1.0]
    out = ruckig_calculate(Ruckig(1), inp, Trajectory(1))
    assert isinstance(out, str) and "Ruckig rejected" in out
    inp.max_velocity = [1.0]
    assert ruckig_calculate(Ruckig(1), inp, Trajectory(1)) == Result.Working


def test_no_module_level_solver_state(arm):
    """Nothing in the package keeps mutable state between calls (caches, registries)."""
    time_parameterize(sine_path(amp=0.3), arm.v_max, arm.a_max, arm.j_max, locked_joint=2)
    assert any(m.__name__ == "planner.timing.topp" for m in sys.modules.values() if isinstance(m, types.ModuleType))
    mods = [m for name, m in sys.modules.items() if name.startswith("planner.timing") and isinstance(m, types.ModuleType)]
    for m in mods:
        for name, val in vars(m).items():
            if name.startswith("__"):
                continue
            assert not isinstance(val, (dict, list, set, bytearray)), f"{m.__name__}.{name} is mutable module state"


_PROBE = """
import sys, numpy as np
import planner.timing as pt
assert "toppra" not in sys.modules, "import planner.timing must not import toppra"
W = np.zeros((5, 6)); W[:, 0] = np.linspace(0, 0.5, 5)
r = pt.time_parameterize(W, np.ones(6), np.ones(6), np.full(6, 10.0), locked_joint=2)
assert r.success, r.reason
assert "toppra" in sys.modules
plt = sys.modules.get("matplotlib.pyplot")
assert plt is None or (plt.__spec__ is not None and getattr(plt, "__file__", None)), "a stand-in pyplot"
print("ok")
"""


def test_toppra_is_imported_normally_and_only_when_timing_runs():
    out = subprocess.run([sys.executable, "-c", _PROBE], check=False, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.strip().endswith("ok"), out.stderr[-2000:]


def test_options_and_result_are_dataclasses():
    import dataclasses

    assert dataclasses.is_dataclass(TimingOptions) and dataclasses.is_dataclass(TimingResult)
    assert np.isnan(TimingResult(False, "too_long", "x", None).velocity_consistency)
