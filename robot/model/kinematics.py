"""A 6R arm's kinematics: its DH table, base and tool frames and limits, with forward kinematics,
the Jacobian and manipulability (numpy), and the closed-form family it belongs to. The IK solvers
build on :class:`Kinematics`; :class:`robot.arm.Arm` adds them on top as one facade."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any, Self

import numpy as np

from robot.core.checks import check_array, check_joint_number, check_joints, check_transform
from robot.core.errors import InputError

from .axes import Model, model_of_chain, near_points
from .dh import DHTable, chain_frames, chain_jacobian, chain_tool, table_from_rows
from .family import KIND, OPW, closed_form_model, nominal_model, pack_constants
from .spatial import invert, rot_x, translation

if TYPE_CHECKING:
    from .urdf import UrdfChain

#: A joint vector is an exact solution when FK of it is this close to the target (m and rad).
EXACT_TOL = 1e-9
#: The widest joint range [rad] (three turns): every equivalent angle inside a range is an IK
#: solution of its own, so the solutions multiply per turn and per joint.
MAX_JOINT_RANGE = 6 * math.pi + 1e-9
#: Accepted rate limits (SI: rad/s, rad/s², rad/s³): far beyond any arm both ways; outside them the
#: timing's arithmetic is not worth trusting.
LIMIT_RANGE = {"v_max": (1e-3, 1e3), "a_max": (1e-3, 1e5), "j_max": (1e-2, 1e7)}

#: Each :attr:`Kinematics.ik_method` in words, as ``ftplan check`` states it.
IK_CLASSES = {"opw": "closed-form OPW", "ur": "closed-form UR", "general": "general 6R, numeric-algebraic"}

_DEG = math.pi / 180.0

#: The paper's arm (docs/design.md §1): standard DH rows (a [m], alpha [rad], d [m], offset [rad]).
PAPER_DH = (
    (0.0, -90 * _DEG, 0.0, 0.0),
    (0.985, 0.0, 0.0, 0.0),
    (0.0, 90 * _DEG, 0.0, 0.0),
    (0.0, -90 * _DEG, -0.765, 0.0),
    (0.0, 90 * _DEG, 0.0, 0.0),
    (0.0, 0.0, 0.382, 0.0),
)


def _vec6(x: Any, name: str, *, positive: bool = False) -> np.ndarray:
    """A per-joint vector ``(6,)`` (a scalar applies to every joint), read-only float64."""
    try:
        v = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number or 6 numbers, got {x!r}") from None
    v = check_array(np.full(6, v) if v.ndim == 0 else v, name, (6,), allow_batch=False).copy()
    if positive and np.any(v <= 0):
        i = int(np.argmax(v <= 0))
        raise InputError(f"{name}: every limit must be > 0, joint {i + 1} has {v[i]}")
    v.setflags(write=False)
    return v


@dataclass(frozen=True, eq=False)
class Kinematics:
    """A 6R serial arm: ``T_base_tool(q) = base · A1(q1) ⋯ A6(q6) · tool`` in standard DH.

    Angles in rad, lengths in m. Limits are per joint ``(6,)``: position ``q_min``/``q_max`` [rad],
    velocity ``v_max`` [rad/s], acceleration ``a_max`` [rad/s²], jerk ``j_max`` [rad/s³].
    Build with :meth:`paper` or :meth:`from_dh`.
    """

    dh: DHTable
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    q_min: np.ndarray = field(default_factory=lambda: np.full(6, -math.pi))
    q_max: np.ndarray = field(default_factory=lambda: np.full(6, math.pi))
    v_max: np.ndarray = field(default_factory=lambda: np.full(6, 0.5))
    a_max: np.ndarray = field(default_factory=lambda: np.full(6, 1.0))
    j_max: np.ndarray = field(default_factory=lambda: np.full(6, 5.0))
    name: str = "custom"
    joint_names: tuple[str, ...] = ("joint1", "joint2", "joint3", "joint4", "joint5", "joint6")
    #: The URDF chain the arm was read from (:meth:`from_urdf`; its link geometry is kept), or None.
    urdf: "UrdfChain | None" = None

    def __post_init__(self) -> None:
        names = tuple(self.joint_names) if not isinstance(self.joint_names, str) else ()
        if len(names) != 6 or not all(isinstance(n, str) and n.strip() for n in names) or len(set(names)) != 6:
            raise InputError(f"joint_names: expected 6 distinct non-empty names, got {self.joint_names!r}")
        object.__setattr__(self, "joint_names", names)
        for nm in ("base", "tool"):
            T = check_transform(getattr(self, nm), nm).copy()
            if T.shape != (4, 4):
                raise InputError(f"{nm}: expected one (4, 4) transform, got shape {T.shape}")
            T.setflags(write=False)
            object.__setattr__(self, nm, T)
        object.__setattr__(self, "q_min", _vec6(self.q_min, "q_min"))
        object.__setattr__(self, "q_max", _vec6(self.q_max, "q_max"))
        bad = self.q_max <= self.q_min
        if np.any(bad):
            i = int(np.argmax(bad))
            raise InputError(f"q_max: joint {i + 1} has q_max = {self.q_max[i]} <= q_min = {self.q_min[i]}")
        wide = self.q_max - self.q_min > MAX_JOINT_RANGE
        if np.any(wide):
            i = int(np.argmax(wide))
            raise InputError(f"q_max: joint {i + 1}'s range of {math.degrees(self.q_max[i] - self.q_min[i]):.6g}° is more than "
                             f"three turns (expected q_max − q_min ≤ 1080°: each turn multiplies the IK solutions)")
        for nm in ("v_max", "a_max", "j_max"):
            v = _vec6(getattr(self, nm), nm, positive=True)
            lo, hi = LIMIT_RANGE[nm]
            out = (v < lo) | (v > hi)
            if np.any(out):
                i = int(np.argmax(out))
                raise InputError(f"{nm}: joint {i + 1} has {v[i]:.4g}, outside any arm's (expected {lo:g} to {hi:g} in SI units)")
            object.__setattr__(self, nm, v)
        if not isinstance(self.name, str):
            raise InputError(f"name: expected a string, got {type(self.name).__name__}")

    # ---------------------------------------------------------------- construction
    @classmethod
    def paper(cls, **limits: Any) -> Self:
        """The paper's arm (Mu et al. 2016, Table 1 read as standard DH; docs/design.md §1).

        The paper prints no limits. Defaults: positions ±180° (its "range of 360°"); velocity 30°/s,
        acceleration 60°/s², jerk 300°/s³ on joints 1–3 and 45°/s, 90°/s², 450°/s³ on the wrist,
        plausible for a 2 m space arm. Override any of ``q_min, q_max, v_max, a_max, j_max``.
        """
        big, wrist = (30.0, 60.0, 300.0), (45.0, 90.0, 450.0)
        defaults: dict[str, Any] = dict(
            q_min=np.full(6, -math.pi), q_max=np.full(6, math.pi),
            v_max=np.array([big[0]] * 3 + [wrist[0]] * 3) * _DEG,
            a_max=np.array([big[1]] * 3 + [wrist[1]] * 3) * _DEG,
            j_max=np.array([big[2]] * 3 + [wrist[2]] * 3) * _DEG,
        )
        defaults.update(limits)
        return cls.from_dh(PAPER_DH, name="paper", **defaults)

    @classmethod
    def preset(cls, name: str, *, base: Any = None, tool: Any = None, **limits: Any) -> Self:
        """A named arm (:data:`robot.model.presets.PRESETS`: ``"paper"``, ``"puma560"``, ``"ur5"``,
        ``"kuka_kr6"``) with its published DH table and limits; ``base``/``tool`` (4, 4) as in
        :meth:`from_dh`; any of ``q_min, q_max, v_max, a_max, j_max`` overrides the preset's."""
        from .presets import preset

        p = preset(name)
        lims = {**p.limits(), **{k: v for k, v in limits.items() if v is not None}}
        return cls.from_dh(p.dh_rows(), base=base, tool=tool, name=p.name, direction=p.direction, **lims)

    @classmethod
    def from_dh(
        cls,
        rows: Sequence[Sequence[float]],
        *,
        convention: str = "standard",
        base: Any = None,
        tool: Any = None,
        q_min: Any = None,
        q_max: Any = None,
        v_max: Any = None,
        a_max: Any = None,
        j_max: Any = None,
        name: str = "custom",
        direction: Any = None,
    ) -> Self:
        """An arm from 6 DH rows ``(a, alpha, d[, offset])`` in m and rad.

        ``convention="modified"`` reads rows as Craig's ``(a_{i-1}, alpha_{i-1}, d_i, offset_i)``.
        ``base``/``tool`` are (4, 4) transforms (``T_world_base``, ``T_flange_tool``). Scalar limits
        apply to every joint. ``direction`` (6 of ±1, default all +1): a joint with −1 turns about −z
        of its DH frame (θ = −q + offset), as when the arm's encoder counts the other way.
        """
        table, conv_base = table_from_rows(rows, convention)
        if direction is not None:
            table = DHTable(table.a, table.alpha, table.d, table.offset, _vec6(direction, "direction"))
        base_T = np.eye(4) if base is None else check_transform(base, "base")
        kw = {k: v for k, v in dict(q_min=q_min, q_max=q_max, v_max=v_max, a_max=a_max, j_max=j_max).items() if v is not None}
        return cls(dh=table, base=base_T @ conv_base, tool=np.eye(4) if tool is None else tool, name=name, **kw)

    @classmethod
    def from_urdf(
        cls,
        path: Any,
        *,
        base_link: str | None = None,
        tip_link: str | None = None,
        base: Any = None,
        tool: Any = None,
        a_max: Any = None,
        j_max: Any = None,
        v_max: Any = None,
        q_min: Any = None,
        q_max: Any = None,
        name: str | None = None,
    ) -> Self:
        """An arm from the 6 revolute joints from ``base_link`` to ``tip_link`` of a URDF file.

        Kinematics: the exact standard-DH model of the joint axes (:func:`robot.model.axes.model_of_chain`;
        a calibrated URDF's tilted axes keep their tilt), checked against the URDF chain's own FK at
        random q (to 5e-10 m, else an error naming the joints); :attr:`ik_method` says which solver it gets.
        Limits: positions and velocities from the URDF (a continuous joint gets ±180°; a velocity
        missing or 0 is an error unless ``v_max`` is given), acceleration and jerk from ``a_max``/``j_max`` (URDF has none); any
        of them can be overridden. ``base`` (4, 4) places base_link in the world (``T_world_base``);
        ``tool`` (4, 4) is an extra ``T_tip_tool``; the tool frame is tip_link's otherwise. The
        chain, with its links' collision and visual geometry, is kept as :attr:`urdf`.
        """
        from .urdf import load_urdf

        chain = load_urdf(path, base_link=base_link, tip_link=tip_link)
        points, dirs, tip = chain.joint_lines()
        model = model_of_chain(points, dirs, tip, chain.fk, chain.path, [j.name for j in chain.joints])
        extra = np.eye(4) if tool is None else check_transform(tool, "tool")
        world = np.eye(4) if base is None else check_transform(base, "base")
        lo = np.array([j.lower if math.isfinite(j.lower) else -math.pi for j in chain.joints])
        hi = np.array([j.upper if math.isfinite(j.upper) else math.pi for j in chain.joints])
        vel = np.array([j.velocity for j in chain.joints])
        slow = [j.name for j in chain.joints if not (math.isfinite(j.velocity) and j.velocity > 0)]
        if slow and v_max is None:
            raise InputError(f"{chain.path}: joint{'s' * (len(slow) > 1)} {', '.join(map(repr, slow))}: no velocity limit "
                             "(<limit velocity=...> missing or 0); expected velocity > 0 [rad/s] in the file, or the limits "
                             "given: [robot.limits] v_max_deg_s in a problem file, Arm.from_urdf(..., v_max=...) in code", "v_max")
        kw = {k: v for k, v in dict(a_max=a_max, j_max=j_max).items() if v is not None}
        return cls(dh=model.dh, base=world @ model.base, tool=model.tool @ extra, q_min=lo if q_min is None else q_min,
                   q_max=hi if q_max is None else q_max, v_max=vel if v_max is None else v_max,
                   name=name or chain.robot_name, joint_names=tuple(j.name for j in chain.joints), urdf=chain, **kw)

    # ---------------------------------------------------------------- derived, cached
    @cached_property
    def _closed_form(self) -> tuple[Model, np.ndarray] | None:
        return closed_form_model(self.dh, self.base, self.tool)

    @cached_property
    def nominal(self) -> Self | None:
        """For an arm without a closed form whose axes lie within 1e-2 of a closed form's layout
        (a calibrated arm): that layout's nominal arm, same joint angles and limits, whose closed-form
        solutions seed Newton steps on this arm's FK (:func:`robot.ik.solutions.solve`); else None."""
        if self.closed_form:
            return None
        m = nominal_model(self.dh, self.base, self.tool)
        if m is None:
            return None
        return replace(self, dh=m.dh, base=m.base, tool=m.tool, urdf=None, name=f"{self.name} (nominal)")

    @property
    def family(self) -> np.ndarray | None:
        """Closed-form kernel parameters ``(10,)`` (see :mod:`robot.ik.closed`), or ``None``: IK is numerical."""
        cf = self._closed_form
        return None if cf is None else cf[1]

    @cached_property
    def model(self) -> Model:
        """The standard-DH description the IK works in: the arm's axes rewritten in the closed form's
        layout (:func:`robot.model.family.closed_form_model`), else the arm's own table."""
        cf = self._closed_form
        return Model(self.dh, self.base, self.tool) if cf is None else cf[0]

    @property
    def ik_method(self) -> str:
        """The IK solver the arm gets, from its joint axes: ``"opw"`` (the paper's ortho-parallel
        layout with a spherical wrist: closed form), ``"ur"`` (three parallel axes: closed form) or
        ``"general"`` (any other 6R arm: every solution by elimination, :mod:`robot.ik.general`)."""
        P = self.family
        if P is None:
            return "general"
        return "opw" if float(P[KIND]) == OPW else "ur"

    @property
    def ik_class(self) -> str:
        """The IK solver class in words (:data:`IK_CLASSES` of :attr:`ik_method`), e.g. "closed-form UR"."""
        return IK_CLASSES[self.ik_method]

    @property
    def closed_form(self) -> bool:
        """Whether the arm's IK is a closed form (:attr:`ik_method` ``"opw"`` or ``"ur"``)."""
        return self.family is not None

    @property
    def opw(self) -> bool:
        """Whether the arm has the paper's (ortho-parallel, spherical-wrist) layout, whose locked-joint
        IK has a closed form of its own (:mod:`robot.ik.locked`)."""
        P = self.family
        return P is not None and float(P[KIND]) == OPW

    def kernel_theta(self, q: Any) -> np.ndarray:
        """The IK model's DH angles of joint vectors ``q (..., 6)`` [rad] (:attr:`model`)."""
        return self.model.dh.theta(np.asarray(q, dtype=np.float64))

    def kernel_joints(self, theta: Any) -> np.ndarray:
        """Joint angles ``(..., 6)`` [rad] of the IK model's DH angles (not wrapped)."""
        return self.model.dh.joints(np.asarray(theta, dtype=np.float64))

    def kernel_angle(self, joint: int, angle: float) -> float:
        """The IK model's DH angle [rad] of joint ``joint`` (numbered 1..6) at ``angle`` [rad]."""
        m = self.model.dh
        return float(m.direction[joint - 1]) * float(angle) + float(m.offset[joint - 1])

    @cached_property
    def _tool_total(self) -> np.ndarray:
        """Constant transform from the model's joint-6 ``Rz·Tz`` frame to the tool: ``Tx(a6)·Rx(α6)·tool``."""
        m = self.model
        return translation([m.dh.a[5], 0.0, 0.0]) @ rot_x(m.dh.alpha[5]) @ m.tool

    @cached_property
    def kernel_base_inv(self) -> np.ndarray:
        """``(4, 4)`` inverse of the IK model's base (:attr:`model`): world poses -> the kernels' base frame."""
        return invert(self.model.base)

    @cached_property
    def _tool_total_inv(self) -> np.ndarray:
        return invert(self._tool_total)

    @cached_property
    def kernel_constants(self) -> np.ndarray:
        """The read-only vector every compiled kernel reads about this arm
        (:func:`robot.model.family.pack_constants`, :data:`robot.model.family.K_SIZE` floats)."""
        return pack_constants(self.family, self.kernel_base_inv, self._tool_total_inv, self.model.dh, self.q_min,
                              self.q_max, self._dh_packed, self.base, self.tool)

    # ---------------------------------------------------------------- kinematics
    @cached_property
    def _dh_packed(self) -> np.ndarray:
        return self.dh.packed

    def link_frames(self, q: Any) -> np.ndarray:
        """World poses of frames 0..6 (0 = base, i = after joint i, before the tool): ``(..., 7, 4, 4)``."""
        q = check_joints(q)
        F = chain_frames(self._dh_packed, self.base, np.ascontiguousarray(q.reshape(-1, 6)))
        return F.reshape(q.shape[:-1] + (7, 4, 4))

    def fk(self, q: Any) -> np.ndarray:
        """Tool pose ``T_world_tool`` for joint angles ``q (..., 6)`` [rad] -> ``(..., 4, 4)``."""
        q = check_joints(q)
        T = chain_tool(self._dh_packed, self.base, self.tool, np.ascontiguousarray(q.reshape(-1, 6)))
        return T.reshape(q.shape[:-1] + (4, 4))

    def jacobian(self, q: Any) -> np.ndarray:
        """Geometric Jacobian of the tool point, world frame, rows ``[v; ω]``: ``(..., 6) -> (..., 6, 6)``."""
        q = check_joints(q)
        J = chain_jacobian(self._dh_packed, self.base, self.tool, np.ascontiguousarray(q.reshape(-1, 6)))
        return J.reshape(q.shape[:-1] + (6, 6))

    def manipulability(self, q: Any, locked_joint: int | None = None) -> np.ndarray:
        """Yoshikawa's measure ``sqrt(det(J Jᵀ))`` = |det J|, ``(..., 6) -> (...)``.

        With ``locked_joint`` (1..6) that joint's column is removed and the measure of the 6×5
        Jacobian is ``sqrt(det(Jᵀ J))``, the product of its singular values (``J Jᵀ`` is singular),
        computed as |det R| of its QR factors: accurate to rounding times J's condition (not its
        square, as det(Jᵀ J) would be), so near a singularity it is still a number and not noise.
        """
        J = self.jacobian(q)
        if locked_joint is None:
            return np.abs(np.linalg.det(J))
        j = check_joint_number(locked_joint, "locked_joint") - 1
        R = np.linalg.qr(np.delete(J, j, axis=-1), mode="r")
        return np.abs(np.diagonal(R, axis1=-2, axis2=-1)).prod(axis=-1)

    @cached_property
    def near_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Points on the joint axes near the arm ``(6, 3)`` [m] and the DH frames' slides to them
        ``(6,)`` [m] (:func:`robot.model.axes.near_points`)."""
        return near_points(Model(self.dh, self.base, self.tool))

    @cached_property
    def reach(self) -> float:
        """An upper bound [m] on the tool point's distance from the base frame's origin, the lesser
        of two: each link moves it by at most √(a² + d²), the tool by its offset; or the path from
        the origin along axis 1 to c_1 and on through the axes' near points c_2 … c_6 to the tool
        point (:attr:`near_points`: each leg has a constant length), which stays tight when a
        calibrated arm's nearly parallel axes put DH lengths hundreds of metres out."""
        dh_bound = float(np.hypot(self.dh.a, self.dh.d).sum() + np.linalg.norm(self.tool[:3, 3]))
        c = self.near_points[0]
        tip = self.fk(np.zeros(6))[:3, 3]
        legs = np.linalg.norm(np.diff(np.vstack([self.base[:3, 3], c, tip]), axis=0), axis=1)
        return min(dh_bound, float(legs.sum()))

    def beyond_reach(self, T: np.ndarray) -> str | None:
        """Why the tool pose ``T (4, 4)`` cannot be reached by any joint vector (its position lies
        beyond :attr:`reach`), or None. Lets IK answer absurd targets without any arithmetic on them."""
        x, y, z = (T[:3, 3] - self.base[:3, 3]).tolist()
        d = math.sqrt(x * x + y * y + z * z)  # plain floats: inf (not an exception) for absurd targets
        if d <= self.reach * (1.0 + 1e-9) + 1e-12:
            return None
        return (f"pose not reachable: its position lies {d:.4g} m from the arm's base, beyond the arm's reach "
                f"of at most {self.reach:.4g} m")

    @cached_property
    def urdf_offsets(self) -> np.ndarray:
        """For an arm read from a URDF: for k = 0..6 the pose of URDF frame k (0 = base_link, k = the
        child link of joint k) in the arm's DH frame k, ``(7, 4, 4)`` (constant; checked at random q to
        1e-9). Raises :class:`InputError` for an arm with no URDF."""
        chain = self.urdf
        if chain is None:
            raise InputError(f"{self.name}: the arm was not read from a URDF (expected Arm.from_urdf)")
        points, dirs, tip = chain.joint_lines()
        world = self.base @ np.linalg.inv(model_of_chain(points, dirs, tip, chain.fk, chain.path).base)  # T_world_base_link
        Q = np.vstack([np.zeros(6), np.random.default_rng(1).uniform(-math.pi, math.pi, (3, 6))])
        off = np.linalg.inv(self.link_frames(Q)) @ (world @ chain.frames(Q))
        gap = float(np.abs(off - off[:1]).max())
        if not gap <= 1e-9:  # pragma: no cover - from_urdf checks the same model against the chain's FK
            raise InputError(f"{chain.path}: the URDF's link frames do not move with the DH model's (by {gap:.3g})")
        out = off[0].copy()
        out.setflags(write=False)
        return out

    def within_limits(self, q: Any, tol: float = 1e-12) -> np.ndarray:
        """Whether joint vectors ``(..., 6)`` lie inside the position limits -> ``(...)`` bool."""
        q = check_joints(q)
        return np.all((q >= self.q_min - tol) & (q <= self.q_max + tol), axis=-1)
