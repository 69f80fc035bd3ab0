"""A plan for people (the terminal summary, :func:`summary`) and for files (the ``plan.json``
dictionary, :func:`plan_dict`): both read a :class:`planner.PlanResult` and nothing else."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from planner.core.strategy import find_spec
from planner.core.units import length
from planner.core.version import ftplan_version
from robot.model.branch import on_branch

from .files import FORMAT_VERSION, plain

if TYPE_CHECKING:
    from planner.core.results import Attempt, GraspCandidate, PlanResult, Selection, TimedPath


def _deg(x: float | None) -> str:
    return "—" if x is None else f"{math.degrees(x):.4f}°"


def headline(r: "PlanResult") -> str:
    p, f = r.problem, r.problem.failure
    if f.mode == "locked":
        return f"{p.name}: joint {f.joint} locked at {_deg(f.angle)}"
    if f.mode == "at_angle":
        return f"{p.name}: joint {f.joint} seizes at {_deg(f.angle)} during the nominal motion"
    return f"{p.name}: joint {f.joint} seizes {f.time:.3f} s into the nominal motion"


def summary(r: "PlanResult") -> str:
    """A few lines: the failure, the grasp chosen and why, the motion, the verification."""
    lines = [headline(r)]
    if r.failure is not None and r.failure.stop is not None and r.failure.success:
        lines.append(f"  failure : {r.failure.reason}")
    if not r.success:
        lines.append(f"  INFEASIBLE at the {r.stage.value} stage: {r.reason}")
        return "\n".join(lines)
    assert r.grasp is not None and r.candidate is not None and r.trajectory is not None and r.acceptance is not None
    c, fig, rep = r.candidate, r.acceptance.figures, r.report
    lines.append(f"  grasp   : γ = {math.degrees(c.gamma):.4f}°{on_branch(c.branch)}"
                 + (f", slide {c.slide * 1e3:.1f} mm" if c.slide else "")
                 + (f", tilt {math.degrees(math.hypot(*c.tilt)):.3f}°" if any(c.tilt) else "")
                 + (f", clearance {c.clearance * 1e3:.1f} mm" if c.clearance is not None else "")
                 + f", manipulability {c.manipulability:.4f}; candidate {_rank(r)} of "
                 f"{sum(x.feasible for x in r.grasp.candidates)} feasible")
    att, tol = fig.get("attitude_deviation"), r.problem.planner.max_attitude_deviation
    strategy = r.path.strategy if r.path else "path"
    if r.path is not None and r.attempts:  # the first pair tried needs no account of the choice
        lines.append(f"  path    : {strategy} — {_short(r.path.reason)}")
    for a in r.attempts:
        lines.append(f"  tried   : candidate {a.index + 1}, {_short(a.describe())}")
    if r.attempts and r.selection is not None:
        lines.append(f"  chosen  : {_short(r.selection.why)}")
    spec = find_spec(strategy)
    name = strategy if spec is None else spec.title
    what = f"the path (reorient, then {name})" if "reorient" in set(r.trajectory.phase.tolist()) else f"the {name}"
    if r.trajectory.duration == 0.0:
        lines.append("  motion  : none — the arm is already at the grasp (a plan of one sample)")
    elif rep["path_duration"] == 0.0:
        lines.append(f"  motion  : {r.trajectory.duration:.3f} s in all; none after the stop — the arm stopped on the grasp")
    else:
        lines.append(f"  motion  : {r.trajectory.duration:.3f} s in all; {what} {rep['path_duration']:.3f} s = "
                     f"{rep['ratio']:.3f} x the lower bound {rep['lower_bound']:.3f} s ({rep['waypoints']} waypoints)")
    if att is not None:
        lines.append(f"  attitude: within {math.degrees(att):.3f}° of the slerp along the line "
                     f"(max_attitude_deviation {math.degrees(tol):.3g}°)")
    if r.path is not None and r.path.trajopt is not None:
        lines.append(f"  optimize: {r.path.trajopt.reason}")
    util = max((v for k, v in fig.items() if k.endswith("_utilization") and v is not None), default=0.0)
    dev = fig.get("path_deviation")
    lines.append(f"  verified: locked joint exact, limits hold (peak {util * 100:.1f}% of a limit)"
                 + ("" if dev is None else f", tool within {length(dev, bound=True)} of the line")
                 + f", goal reached to {length(fig.get('goal_position_error') or 0.0, bound=True)}")
    line = clearance_line(fig, r.acceptance.clearance_pair, r.acceptance.measured_pair, r.problem.clearance.min_clearance)
    if line:
        lines.append(f"  clearance: {line}")
    if r.acceptance.torques is not None:
        lines.append(f"  torques : {torque_line(r.acceptance.torques)}")
    lines.extend(f"  WARNING : {w}" for w in r.acceptance.warnings)
    return "\n".join(lines)


def clearance_line(fig: dict[str, float | None], pair: str | None, measured_pair: str | None, need: float) -> str:
    """The acceptance's clearance in a line: the certified lower bound [m] over the checked motion
    (where it is least), the closest distance measured (at a sample or on the motion interpolated
    between samples: its time and pair) and the requirement; "" without geometry."""
    cmin, ct, cn = fig.get("clearance_min"), fig.get("clearance_min_time"), fig.get("clearance_samples")
    if cmin is None or ct is None or cn is None:
        return ""
    meas, mt = fig.get("clearance_measured_min"), fig.get("clearance_measured_time")
    closest = "" if meas is None or mt is None else (
        f" (closest measured {meas * 1e3:.1f} mm at t = {mt:.3f} s" + (f", {measured_pair}" if measured_pair else "") + ")")
    where = f" at t = {ct:.3f} s" + (f", {pair}" if pair else "")
    return (f"certified ≥ {cmin * 1e3:.1f} mm{closest} over the planned motion ({int(cn)} samples and the motion between "
            f"them); the bound is least{where} (required {need * 1e3:.1f} mm)")


def torque_line(rep: Any) -> str:
    """The verifier's torques in a line: the motors' peak against its limit, the brake's load."""
    j = rep.joint - 1
    free = [k for k in range(6) if k != j]
    limited = [i for i in free if math.isfinite(rep.limits_before[i])]
    k = max(limited, key=lambda i: rep.peak[i] / rep.limits_before[i]) if limited else max(free, key=lambda i: rep.peak[i])
    lim = rep.limits_before[k]
    motor = (f"motors peak {rep.peak[k]:.3g} N·m on joint {k + 1}" + (f" ({100 * rep.peak[k] / lim:.1f}% of its {lim:.4g})"
                                                                     if math.isfinite(lim) else " (no limit given)"))
    bl = rep.limits_after[j]
    brake = (f"joint {j + 1}'s brake holds up to {rep.brake_peak:.3g} N·m" + (f" ({100 * rep.brake_peak / bl:.1f}% of its {bl:.4g})"
                                                                              if math.isfinite(bl) else "")
             + f", {rep.holding:.3g} N·m at rest at the end")
    return f"{motor}; {brake}" + ("; inertias ASSUMED" if rep.assumed else "")


def _short(text: str, n: int = 320) -> str:
    return text if len(text) <= n else text[: n - 1] + "…"


def _rank(r: "PlanResult") -> int:
    g, c = r.grasp, r.candidate
    assert g is not None and c is not None
    feas = [x for x in g.candidates if x.feasible]
    return next((i + 1 for i, x in enumerate(feas) if x is c), 1)


def candidate_dict(c: "GraspCandidate") -> dict[str, Any]:
    return {"gamma_rad": c.gamma, "slide_m": c.slide, "tilt_rad": list(c.tilt), "branch": str(c.branch),
            "q_rad": c.q.tolist(), "pose": c.pose.tolist(), "objective": c.objective, "terms": dict(c.terms),
            "manipulability": c.manipulability, "clearance_m": c.clearance, "feasible": c.feasible,
            "rejected": c.rejected, "active": list(c.active), "nlp_status": c.nlp_status}


def attempt_dict(a: "Attempt") -> dict[str, Any]:
    return {"candidate": a.index, "gamma_rad": a.candidate.gamma, "branch": str(a.candidate.branch),
            "strategy": a.strategy, "stage": a.stage.value, "reason": a.reason}


def selection_dict(s: "Selection") -> dict[str, Any]:
    """How the winner was chosen: the search order, the pairs tried with their outcome, the winner and why."""
    return {"order": s.order, "strategies": list(s.strategies), "candidates": s.candidates, "poses": s.poses,
            "tried": [{"candidate": i, "strategy": st, "outcome": out} for i, st, out in s.tried],
            "winner": None if s.winner is None else {"candidate": s.winner[0], "strategy": s.winner[1]}, "why": s.why}


def timing_dict(tm: "TimedPath") -> dict[str, Any]:
    """The timing stage's figures [s] and each timed segment with its phase."""
    return {"success": tm.success, "status": tm.status.value, "reason": tm.reason, "duration": tm.duration,
            "lower_bound": tm.lower_bound, "toppra_duration": tm.toppra_duration,
            "ruckig_p2p_duration": tm.ruckig_p2p_duration, "ratio": tm.ratio,
            "segments": [{"phase": ph, **s.to_dict()} for ph, s in zip(tm.phases, tm.segments)]}


def plan_dict(r: "PlanResult") -> dict[str, Any]:
    """``plan.json``'s contents, strict JSON values (:func:`planner.output.files.plain`: no NaN or
    inf), each fact once; the layout ``docs/plan.schema.json`` documents."""
    return plain({
        "format_version": FORMAT_VERSION, "ftplan_version": ftplan_version(),
        "success": r.success, "status": r.status.value, "stage": r.stage.value, "reason": r.reason,
        "problem": r.problem.to_dict(),
        "failure": _failure(r),
        "grasp": _grasp(r),
        "path": _path(r),
        "attempts": [attempt_dict(a) for a in r.attempts],
        "selection": None if r.selection is None else selection_dict(r.selection),
        "timing": None if r.timing is None else timing_dict(r.timing),
        "acceptance": None if r.acceptance is None else r.acceptance.to_dict(),
        "trajectory": _trajectory(r),
        "stage_times_s": dict(r.stage_times),
    })


def _failure(r: "PlanResult") -> dict[str, Any] | None:
    f = r.failure
    if f is None:
        return None
    out: dict[str, Any] = {"joint": f.joint, "mode": r.problem.failure.mode, "angle_rad": f.angle,
                           "q_start_rad": f.q_start.tolist(), "reason": f.reason, "t_fail_s": None}
    s = f.stop
    if s is not None:
        out.update(t_fail_s=s.t_fail, q_fail_rad=s.q_fail.tolist(), qd_fail_rad_s=s.qd_fail.tolist(),
                   stop_end_s=float(s.stop.t[-1]) if len(s.stop) else s.t_fail)
    return out


def _grasp(r: "PlanResult") -> dict[str, Any] | None:
    g = r.grasp
    if g is None:
        return None
    idx = next((i for i, c in enumerate(g.candidates) if c is r.candidate), None)
    chosen = None if r.candidate is None else {"index": idx, **candidate_dict(r.candidate)}
    return {"status": g.status.value, "reason": g.reason, "chosen": chosen, "diagnostics": dict(g.diagnostics),
            "candidates": [candidate_dict(c) for c in g.candidates]}


def _path(r: "PlanResult") -> dict[str, Any] | None:
    pr = r.path
    if pr is None:
        return None
    out: dict[str, Any] = {"strategy": pr.strategy, "reason": pr.reason, "line": None, "optimization": None}
    if pr.line is not None:
        ln = pr.line
        out["line"] = {"waypoints": len(ln.q), "branch": str(ln.branch), "start_point_m": ln.line[0, :3, 3].tolist(),
                       "end_point_m": ln.line[-1, :3, 3].tolist(), "attitude_deviation_rad": ln.attitude_deviation,
                       "gamma_rad": ln.gamma.tolist()}
    if pr.trajopt is not None:
        out["optimization"] = pr.trajopt.to_dict()
    return out


def _trajectory(r: "PlanResult") -> dict[str, Any] | None:
    tr = r.trajectory
    if tr is None:
        return None
    return {"joint_names": list(r.problem.arm.joint_names), "goal_q_rad": tr.q[-1].tolist(),
            "phases": [{"name": k, "t0_s": a, "t1_s": b} for k, (a, b) in r.phases.items()]}
