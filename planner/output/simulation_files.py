"""The tracking simulation's files: its four figures (:mod:`planner.output.plots.simulation`) and
its figures in plan.json's ``simulation`` block. ``ftplan plan --simulate`` writes them with the
plan; ``ftplan simulate DIR`` writes them beside a written, verified plan, updating plan.json's
block and its files list under the directory's lock, so no figure is ever left beside a plan.json
that does not describe it (a plan run without ``--simulate`` removes them)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from planner.output import files as io
from planner.output.plots.simulation import NAMES as SIMULATION_PLOTS
from planner.output.plots.simulation import PAPER_ATTITUDE_BOUND_DEG, write_simulation_plots

if TYPE_CHECKING:
    from planner.problem.simulation import SimulationSpec
    from planner.simulation import SimulationResult

__all__ = ["SIMULATION_PLOTS", "simulation_block", "simulation_lines", "spec_of_block", "write_simulation"]


def simulation_block(sim: "SimulationResult") -> dict[str, Any]:
    """plan.json's ``simulation`` block: the figures (:meth:`SimulationResult.to_dict`), strict JSON."""
    return io.plain(sim.to_dict())


def spec_of_block(block: Any) -> "SimulationSpec | None":
    """The settings plan.json's ``simulation`` block records, to simulate the same again (``ftplan
    view`` draws its chart); None when the block is not one this ftplan writes."""
    from planner.problem.simulation import SimulationSpec
    from robot.core.errors import InputError

    if not isinstance(block, dict):
        return None
    explicit = block.get("gains_from") == "explicit"
    try:
        return SimulationSpec(scenario=block["scenario"], integrator=block["integrator"], step=block["step_s"],
                              control_period=block["control_period_s"], bandwidth=block["bandwidth_rad_s"],
                              damping=block["damping"], kp=block["kp_Nm_rad"] if explicit else None,
                              kd=block["kd_Nms_rad"] if explicit else None, feedforward=block["feedforward"],
                              saturate=block["saturate"])
    except (KeyError, TypeError, InputError):
        return None


def write_simulation(od: io.OutputDir, sim: "SimulationResult", plots: bool = True) -> list[str]:
    """The simulation's figures into ``od`` (not yet committed); returns the names written."""
    if not plots:
        return []
    return [p.name for p in write_simulation_plots(sim, od.file(SIMULATION_PLOTS[0]).parent)]


def simulation_lines(sim: "SimulationResult") -> list[str]:
    """The simulation in a few lines for a person: the tool's tracking error beside the paper's
    "< 2°", the torques against their limits, the brake, the base's reaction."""
    d = sim.to_dict()
    s = sim.spec
    ctl = "PD + computed-torque feed-forward" if s.feedforward else "PD only"
    gains = (f"ω = {s.bandwidth:g} rad/s, ζ = {s.damping:g}" if s.kp is None else "explicit kp, kd")
    att = math.degrees(sim.max_attitude_error)
    verdict = "within" if att < PAPER_ATTITUDE_BOUND_DEG else "ABOVE"
    lines = [f"  simulate: {s.scenario}, {ctl} ({gains}), {s.integrator} at {1e3 * s.step:g} ms, control every "
             f"{1e3 * s.control_period:g} ms; {sim.real_time_factor:.0f}x real time"
             + ("; inertias ASSUMED" if sim.assumed else ""),
             f"  tracking: tool within {1e3 * sim.max_position_error:.2f} mm and {att:.3f}° ({verdict} the paper's "
             f"< {PAPER_ATTITUDE_BOUND_DEG:g}°)"]
    over = [(r, k + 1) for k, r in enumerate(d.get("torque_peak_over_limit") or []) if r is not None]
    if over:
        r, k = max(over)
        sat = [k + 1 for k, x in enumerate(sim.saturation_time) if x > 0]
        lines.append(f"  motors  : peak {100 * r:.1f}% of a torque limit (joint {k})"
                     + (f"; saturated on joint{'s' * (len(sat) > 1)} {', '.join(map(str, sat))}" if sat else ""))
    if d.get("brake_peak_Nm") is not None:
        lim = d.get("brake_limit_Nm")
        lines.append(f"  brake   : joint {sim.joint} holds up to {d['brake_peak_Nm']:.3g} N·m"
                     + (f" of {lim:.4g}" if lim is not None else "")
                     + (f" (ABOVE its holding limit, x{d['brake_peak_Nm'] / lim:.3g}: a real brake would slip, the model "
                        "holds it)" if lim is not None and d["brake_peak_Nm"] > lim else "")
                     + ("" if sim.engaged_at is None else f", engaged at t = {sim.engaged_at:.3f} s")
                     + f"; base feels up to {d['max_base_force_N']:.3g} N and {d['max_base_moment_Nm']:.3g} N·m")
    return lines
