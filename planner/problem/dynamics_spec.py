"""``[robot.dynamics]`` and ``[simulation]`` of a problem file -> :class:`~robot.dynamics.params.DynamicsParams`
and :class:`~planner.problem.simulation.SimulationSpec` (``docs/problem-format.md``).

The reader checks what the file says (types, shapes, unknown keys); the physical rules are
:mod:`robot.dynamics`'s: the parameters check themselves and :func:`~robot.dynamics.build.dynamics_of`
builds the arm's model at load time, so a mass < 0, an inertia no rigid body has, a centre of mass
off its link or a joint that moves nothing is said when the file is read. Their
:class:`~robot.core.errors.InputError` names a field (``link3.mass``, ``torque_max``), mapped here to
the file's key (``robot.dynamics.links[3].mass_kg``, ``robot.dynamics.torque_max_nm``). In those
keys ``links[k]`` is link k, 1–6 (the k-th ``[[robot.dynamics.links]]`` table, moving with joint k).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from robot import Arm
from robot.core.checks import echo
from robot.core.errors import InputError
from robot.dynamics.params import DynamicsParams, LinkInertia
from robot.dynamics.presets import PRESETS

from .envelope import MAX_LENGTH
from .errors import ProblemError
from .simulation import INTEGRATORS, SCENARIOS, SimulationSpec
from .table import Table, array, built, number, typename

#: :class:`DynamicsParams`' per-joint fields -> the keys of ``[robot.dynamics]`` that state them (a number or 6).
JOINT_KEYS = {"armature": "armature_kg_m2", "viscous": "friction_viscous_nm_s_rad", "coulomb": "friction_coulomb_nm",
              "torque_max": "torque_max_nm", "brake_torque_max": "brake_torque_max_nm"}
#: Every field of :class:`DynamicsParams` a key of ``[robot.dynamics]`` states.
PARAM_KEYS = {"gravity": "gravity_m_s2", **JOINT_KEYS}
#: :class:`LinkInertia`'s fields -> the keys of a ``[[robot.dynamics.links]]`` table (``com``: ``com_m`` / ``com_mm``).
LINK_KEYS = {"mass": "mass_kg", "inertia": "inertia_kg_m2"}
#: :class:`SimulationSpec`'s fields named otherwise in ``[simulation]``.
SIMULATION_KEYS = {"bandwidth": "bandwidth_rad_s", "kp": "kp_nm_rad", "kd": "kd_nm_s_rad"}
#: The largest magnitude each key accepts, in SI, and its unit: beyond any arm's, and far from
#: float64's overflow in the model's arithmetic (a link of 1e300 kg made the inertia matrix look
#: singular, an inertia of 1e308 kg·m² overflowed its eigenvalues).
LIMITS = {"mass_kg": (1e6, "kg"), "inertia_kg_m2": (1e9, "kg·m²"), "com": (MAX_LENGTH, "m"), "gravity_m_s2": (1e3, "m/s²"),
          "armature_kg_m2": (1e6, "kg·m²"), "friction_viscous_nm_s_rad": (1e9, "N·m·s/rad"), "friction_coulomb_nm": (1e9, "N·m"),
          "torque_max_nm": (1e9, "N·m"), "brake_torque_max_nm": (1e9, "N·m"), "kp_nm_rad": (1e12, "N·m/rad"),
          "kd_nm_s_rad": (1e12, "N·m·s/rad")}
_NEEDS = "preset = \"paper\" or 6 [[robot.dynamics.links]] tables, link k's mass_kg, com_m and inertia_kg_m2"


def read_dynamics(t: Table | None, sim: Table | None, arm: Arm) -> tuple[DynamicsParams | None, SimulationSpec | None]:
    """``[robot.dynamics]`` (``t``) and ``[simulation]`` (``sim``) of a problem on ``arm``, the arm's
    dynamic model built once to check them. A URDF arm without ``[robot.dynamics]`` that is
    simulated takes its links from the URDF; otherwise a simulation needs ``[robot.dynamics]``."""
    params = None if t is None else _dynamics(t, arm)
    spec = None if sim is None else _simulation(sim)
    if t is None:
        return (None if sim is None else _from_urdf(sim, arm)), spec
    assert params is not None
    _check_model(t, arm, params)
    return params, spec


def _from_urdf(sim: Table, arm: Arm) -> DynamicsParams:
    """The dynamics of a simulated problem without ``[robot.dynamics]``: a URDF arm's own."""
    if arm.urdf is None:
        raise ProblemError(sim.src, "simulation", f"needs [robot.dynamics] with {_NEEDS} (a DH or preset arm has no "
                           "inertias of its own)")
    from robot.dynamics.build import dynamics_of, links_from_urdf  # pinocchio: only for a problem with dynamics

    try:
        links_from_urdf(arm)
    except InputError as exc:
        raise ProblemError(sim.src, "simulation", f"needs [robot.dynamics] with {_NEEDS}: {exc}") from None
    params = DynamicsParams(source=_urdf_source(arm))
    try:
        dynamics_of(arm, params)
    except InputError as exc:  # the URDF's numbers are at fault
        raise ProblemError(sim.src, "robot.urdf", str(exc)) from None
    return params


def _dynamics(t: Table, arm: Arm) -> DynamicsParams:
    """``[robot.dynamics]``: a preset's assumed values and their overrides, the file's own links, or
    (a URDF arm) the URDF's links."""
    preset = t.string("preset", None, tuple(PRESETS))
    links = _link_tables(t)
    kw: dict[str, Any] = {}
    g = t.raw("gravity_m_s2")
    if g is not None:
        kw["gravity"] = within(t, "gravity_m_s2", array(g, t, "gravity_m_s2", (3,)))
    for name, key in JOINT_KEYS.items():
        v = per_joint(t, key)
        if v is not None:
            kw[name] = v
    assumed = flag(t, "assumed")
    t.finish()
    if preset is not None and links:
        raise t.err("links", f"given together with preset = {echo(preset)} (expected one: the preset's assumed links, or "
                    "the arm's own in 6 [[robot.dynamics.links]] tables)")
    if preset is None and not links and arm.urdf is None:
        raise t.missing(["links", "preset"], f"expected {_NEEDS}; a DH or preset arm has no inertias of its own")
    if links and len(links) != 6:
        raise t.err("links", f"{len(links)} [[robot.dynamics.links]] tables (expected 6: link 1..6, link k moving with joint k)")
    if assumed is not None:
        kw["assumed"] = assumed
    try:
        if preset is not None:
            told = [PARAM_KEYS[k] for k in kw if k in PARAM_KEYS]
            params = PRESETS[preset](arm, **kw)
            return replace(params, source=f"{params.source}; the problem file gives {', '.join(told)}") if told else params
        if links:
            return DynamicsParams(links=tuple(_link(lt, k + 1) for k, lt in enumerate(links)),
                                  source="[[robot.dynamics.links]] of the problem file", **kw)
        return DynamicsParams(source=_urdf_source(arm), **kw)
    except InputError as exc:
        raise named(t, exc) from None


def _urdf_source(arm: Arm) -> str:
    """Where a URDF arm's links come from, in words (the file's name: a plan says it on any machine)."""
    return f"the URDF's <inertial> elements ({Path(arm.urdf.path).name if arm.urdf else ''})"


def _link_tables(t: Table) -> list[Table]:
    """The ``[[robot.dynamics.links]]`` tables, each named by its link's number (``links[1]`` .. ``links[6]``)."""
    v = t.data.get("links")
    if not isinstance(v, list):
        return t.tables("links")  # absent, one table, or its error
    t.known.add("links")
    return [Table(x, f"{t.key('links')}[{i + 1}]", t.src, t.base_dir) for i, x in enumerate(v)]


def _link(t: Table, k: int) -> LinkInertia:
    """One ``[[robot.dynamics.links]]`` table: link ``k`` (1..6)."""
    com = t.quantity("com", "length", None, shape=(3,))
    inertia = t.raw("inertia_kg_m2")
    mass = within(t, "mass_kg", t.number("mass_kg", None))
    t.finish()
    within(t, "com", com, t.written("com"))
    if inertia is not None:
        if isinstance(inertia, list) and len(inertia) != 3:
            raise t.err("inertia_kg_m2", f"{len(inertia)} entries (expected a 3x3 matrix about the centre of mass, or 3 "
                        "principal moments about the link frame's axes, in kg·m²)")
        square = isinstance(inertia, list) and bool(inertia) and isinstance(inertia[0], list)
        inertia = within(t, "inertia_kg_m2", array(inertia, t, "inertia_kg_m2", (3, 3) if square else (3,)))
    if mass is None:
        raise t.missing(["mass_kg"], f"expected link {k}'s mass in kg")
    if com is None:
        raise t.missing(["com_m", "com_mm"], f"expected link {k}'s centre of mass, 3 numbers in DH frame {k}")
    if inertia is None:
        raise t.missing(["inertia_kg_m2"], f"expected link {k}'s inertia about its centre of mass: a 3x3 matrix or 3 "
                        "principal moments, in kg·m²")
    return LinkInertia(mass, com, inertia, f"link{k}")


def _check_model(t: Table, arm: Arm, params: DynamicsParams) -> None:
    """Build the arm's dynamic model now: every physical error is said at load time."""
    from robot.dynamics.build import dynamics_of  # pinocchio: only for a problem with dynamics

    try:
        dynamics_of(arm, params)
    except InputError as exc:
        raise named(t, exc) from None


def named(t: Table, exc: InputError) -> ProblemError:
    """``exc`` from :mod:`robot.dynamics` as the file's error: its argument (``link3.com``,
    ``torque_max``, ``links``) named by the key of ``[robot.dynamics]`` (table ``t``) that states
    it, with the unit the file wrote. A link's fault is ``robot.urdf``'s for links from the URDF,
    ``robot.dynamics.preset``'s for a preset's."""
    if isinstance(exc, ProblemError):  # the reading of a link table: named already
        return exc
    arg = exc.argument or ""
    msg = str(exc)
    what = msg[len(arg) + 2:] if arg and msg.startswith(arg + ": ") else msg
    m = re.fullmatch(r"link([1-6])\.(mass|com|inertia)", arg)
    if m or arg == "links":
        if "preset" in t.data:
            return t.err("preset", msg)
        if "links" not in t.data:
            return ProblemError(t.src, "robot.urdf", msg)
    if m:
        k, field = int(m[1]), m[2]
        lt = Table(t.data["links"][k - 1], f"{t.key('links')}[{k}]", t.src, t.base_dir)
        return lt.err(lt.written("com") if field == "com" else LINK_KEYS[field], f"link {k}: {what}")
    if arg in PARAM_KEYS or arg == "links":
        return t.err(PARAM_KEYS.get(arg, arg), what)
    return ProblemError(t.src, t.path, msg)


def _simulation(t: Table) -> SimulationSpec:
    """``[simulation]``: the tracking simulation's settings, defaults :class:`SimulationSpec`'s."""
    kw: dict[str, Any] = {
        "scenario": t.string("scenario", None, SCENARIOS), "integrator": t.string("integrator", None, INTEGRATORS),
        "step": t.quantity("step", "time", None), "control_period": t.quantity("control_period", "time", None),
        "bandwidth": t.number("bandwidth_rad_s", None), "damping": t.number("damping", None),
        "kp": per_joint(t, "kp_nm_rad"), "kd": per_joint(t, "kd_nm_s_rad"),
        "feedforward": flag(t, "feedforward"), "saturate": flag(t, "saturate"),
    }
    t.finish()
    return built(t, lambda: SimulationSpec(**{k: v for k, v in kw.items() if v is not None}), SIMULATION_KEYS)


def per_joint(t: Table, k: str) -> float | np.ndarray | None:
    """Key ``k``: one number (every joint) or 6 (joint 1..6), or None when absent."""
    v = t.raw(k)
    if v is None:
        return None
    if isinstance(v, list):
        if len(v) != 6:
            raise t.err(k, f"{len(v)} entries (expected a number, or 6: one per joint)")
        return within(t, k, array(v, t, k, (6,)))
    return within(t, k, number(v, t, k))


def flag(t: Table, k: str) -> bool | None:
    """Key ``k``: true or false, or None when absent."""
    v = t.raw(k)
    if v is not None and not isinstance(v, bool):
        raise t.err(k, f"expected true or false, got {typename(v)} {echo(v)}")
    return v


def within(t: Table, family: str, v: Any, key: str | None = None) -> Any:
    """``v`` (a number or an array in SI, or None) if no entry's magnitude exceeds :data:`LIMITS`
    ``[family]``; else the error naming ``key`` (default ``family``)."""
    hi, unit = LIMITS[family]
    if v is not None and float(np.max(np.abs(v))) > hi:
        raise t.err(key or family, f"{float(np.max(np.abs(v))):.4g} {unit} is beyond any arm's (expected at most {hi:g} {unit})")
    return v
