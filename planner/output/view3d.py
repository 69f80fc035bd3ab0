"""A planned motion in 3-D as one self-contained HTML page: no server, no network, every script inlined.

The page (:func:`render_html`, :func:`write_html`) draws the scene with three.js (WebGL: depth-tested,
lit; vendored in ``planner/output/vendor``, see its README) and orbits with three.js's OrbitControls
(drag to turn, shift- or right-drag to pan, the wheel to zoom, a double click to reset): the static
bodies (target, obstacles), the arm at the time a slider chooses (with play/pause), the tool's path
over the whole motion, the straight line it should follow and the tool's position now; beside it the
values now and the list of bodies (click: show/hide); under it the clearance over time (when given),
with its minimum and the pair of bodies there. ``#t=<s>`` in the page's address sets the slider's
time (also ``az``, ``el`` [deg] and ``zoom``, e.g. ``view.html#t=1.5&az=30&el=20&zoom=1.5``).

Data in SI (m, s) here; the page shows mm and s. The page marks its state on ``<html>`` for tests:
``data-view3d="ok"`` after the first draw, ``"error"`` (with ``data-view3d-error``) once any script
error or ``console.error`` happens; without WebGL it says so in place of the 3-D view
(``data-view3d-webgl="none"``) and still shows the chart and the values.

:func:`arm_meshes` builds stand-in link geometry (one capsule per link segment) from an arm's DH
frames, for when no real link geometry is at hand.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robot.collision.shapes import Shape
from robot.core.errors import InputError

if TYPE_CHECKING:
    import trimesh

    from robot.collision.shapes import Body
    from robot.model.kinematics import Kinematics

__all__ = ["Mesh", "ViewData", "render_html", "write_html", "arm_meshes", "skeleton_points", "ARM_COLORS", "OBSTACLE_COLOR", "TARGET_COLOR"]

#: Default colours (CSS): the arm's links alternate between these; obstacles and the target.
ARM_COLORS = ("#e8843c", "#f2b366")
OBSTACLE_COLOR = "#7f8fa6"
TARGET_COLOR = "#3fae5a"
#: The base plate of :func:`arm_meshes`.
BASE_COLOR = "#5c6470"

_MM = 1000.0  # mm per m
#: Our scripts, inlined in this order into one ``<script>`` after three.js (each at most 600 lines).
_ASSETS = ("view3d_chart.js", "view3d.js")
#: three.js and OrbitControls bundled into one file (vendor/README.md says how it was made).
_THREE = "vendor/three.min.js"


# --------------------------------------------------------------------------------------------
# Data
# --------------------------------------------------------------------------------------------

def _finite(a: Any, name: str, tail: tuple[int, ...], *, ndim: int, allow_nan: bool = False) -> np.ndarray:
    """``a`` as a float64 array of ``ndim`` dimensions whose trailing shape is ``tail``."""
    try:
        x = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected an array of numbers, got {type(a).__name__}") from None
    if x.ndim != ndim or x.shape[x.ndim - len(tail):] != tail:
        want = "(" + ", ".join(["n"] * (ndim - len(tail)) + [str(k) for k in tail]) + ("," if ndim == 1 and not tail else "") + ")"
        raise InputError(f"{name}: expected shape {want}, got {x.shape}")
    bad = ~np.isfinite(x) & ~(np.isnan(x) if allow_nan else np.zeros_like(x, dtype=bool))
    if np.any(bad):
        raise InputError(f"{name}: expected finite numbers, got {x[bad].ravel()[0]}")
    return x


def _text(s: Any, name: str, *, empty: bool = True) -> str:
    if not isinstance(s, str) or (not empty and not s.strip()):
        raise InputError(f"{name}: expected a {'' if empty else 'non-empty '}string, got {s!r}")
    return s


@dataclass(frozen=True, eq=False)
class Mesh:
    """One body's triangle mesh: ``vertices (V, 3)`` [m] in the body's frame, ``faces (F, 3)`` int
    (indices into vertices; outward-wound if the mesh is closed), ``color`` a CSS colour and ``name``
    shown by the page's legend and tooltip."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    color: str

    def __post_init__(self) -> None:
        name = _text(self.name, "Mesh.name", empty=False)
        _text(self.color, f"{name}.color", empty=False)
        V = _finite(self.vertices, f"{name}.vertices", (3,), ndim=2)
        try:
            F = np.asarray(self.faces)
        except (TypeError, ValueError):
            raise InputError(f"{name}.faces: expected an (F, 3) integer array") from None
        if F.ndim != 2 or F.shape[1] != 3 or (F.size and not np.issubdtype(F.dtype, np.integer)):
            raise InputError(f"{name}.faces: expected an (F, 3) integer array, got shape {F.shape} of {F.dtype}")
        F = F.astype(np.int64)
        if F.size and (F.min() < 0 or F.max() >= len(V)):
            raise InputError(f"{name}.faces: vertex indices must lie in 0..{len(V) - 1}, got {F.min()}..{F.max()}")
        object.__setattr__(self, "vertices", V)
        object.__setattr__(self, "faces", F)

    @classmethod
    def from_trimesh(cls, name: str, mesh: "trimesh.Trimesh", color: str) -> "Mesh":
        """A mesh from a ``trimesh.Trimesh`` (its vertices [m] as they are)."""
        return cls(name, np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64), color)

    @classmethod
    def from_body(cls, body: "Body", color: str, *, sections: int = 24, name: str | None = None) -> "Mesh":
        """One mesh of all the shapes of a :class:`robot.shapes.Body` (in the body's frame), curved
        shapes faceted with ``sections`` segments round."""
        parts = [s.to_trimesh(sections) for s in body.shapes]
        V, F, n = [], [], 0
        for m in parts:
            V.append(np.asarray(m.vertices, dtype=np.float64))
            F.append(np.asarray(m.faces, dtype=np.int64) + n)
            n += len(m.vertices)
        return cls(name or body.name, np.concatenate(V), np.concatenate(F), color)


@dataclass(frozen=True, eq=False)
class ViewData:
    """What the page shows. ``N`` time samples, ``M = len(moving)`` moving bodies.

    * ``title``, ``subtitle``: the page's heading (e.g. the problem's name and the result's reason);
    * ``static``: meshes in the world frame (target, obstacles);
    * ``moving``: meshes each in its own body frame, placed by ``poses (N, M, 4, 4)`` (world_from_body);
    * ``t (N,)`` [s], increasing; ``tool (N, 3)`` [m] the tool position per sample;
    * ``line (K, 3)`` [m]: the straight line (polyline) the tool should follow, or None;
    * ``clearance (N,)`` [m]: signed clearance per sample (NaN: not measured), or None;
    * ``min_clearance`` [m]: the minimum to mark (default: the series' minimum);
    * ``closest``: ``N`` names ("bodyA–bodyB") of the closest pair per sample, or None;
    * ``phases``: ``N`` phase labels ("nominal", "stop", "line", "approach", "free", …), or None;
    * ``tracking (N,)`` [rad]: the simulated tool's attitude error per sample (NaN: not simulated
      there), or None; ``tracking_note``: what was simulated, in words (the chart's label).
    """

    title: str
    subtitle: str
    static: tuple[Mesh, ...]
    moving: tuple[Mesh, ...]
    poses: np.ndarray
    t: np.ndarray
    tool: np.ndarray
    line: np.ndarray | None = None
    clearance: np.ndarray | None = None
    min_clearance: float | None = None
    closest: tuple[str, ...] | None = None
    phases: tuple[str, ...] | None = None
    tracking: np.ndarray | None = None
    tracking_note: str | None = None

    def __post_init__(self) -> None:
        set_ = lambda k, v: object.__setattr__(self, k, v)
        _text(self.title, "title")
        _text(self.subtitle, "subtitle")
        for nm in ("static", "moving"):
            ms = tuple(getattr(self, nm))
            if not all(isinstance(m, Mesh) for m in ms):
                raise InputError(f"{nm}: expected a sequence of Mesh")
            set_(nm, ms)
        t = _finite(self.t, "t", (), ndim=1)
        n = len(t)
        if n == 0:
            raise InputError("t: expected at least one time sample")
        if np.any(np.diff(t) < 0):
            raise InputError("t: expected non-decreasing times [s]")
        set_("t", t)
        P = _finite(self.poses, "poses", (len(self.moving), 4, 4), ndim=4)
        if len(P) != n:
            raise InputError(f"poses: expected {n} time samples (one per t), got {len(P)}")
        set_("poses", P)
        tool = _finite(self.tool, "tool", (3,), ndim=2)
        if len(tool) != n:
            raise InputError(f"tool: expected {n} positions (one per t), got {len(tool)}")
        set_("tool", tool)
        if self.line is not None:
            set_("line", _finite(self.line, "line", (3,), ndim=2))
        if self.clearance is not None:
            c = _finite(self.clearance, "clearance", (), ndim=1, allow_nan=True)
            if len(c) != n:
                raise InputError(f"clearance: expected {n} values (one per t), got {len(c)}")
            set_("clearance", c if np.any(np.isfinite(c)) else None)
        if self.tracking is not None:
            e = _finite(self.tracking, "tracking", (), ndim=1, allow_nan=True)
            if len(e) != n:
                raise InputError(f"tracking: expected {n} values (one per t), got {len(e)}")
            set_("tracking", e if np.any(np.isfinite(e)) else None)
        if self.min_clearance is not None:
            v = self.min_clearance
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(float(v)):
                raise InputError(f"min_clearance: expected a finite number [m], got {v!r}")
            set_("min_clearance", float(v))
        for nm in ("closest", "phases"):
            labels = getattr(self, nm)
            if labels is None:
                continue
            if isinstance(labels, str) or len(labels) != n or not all(isinstance(s, str) for s in labels):
                raise InputError(f"{nm}: expected {n} strings (one per t)")
            set_(nm, tuple(labels))

    @property
    def min_index(self) -> int | None:
        """The sample of least clearance, or None without clearance data."""
        if self.clearance is None:
            return None
        return int(np.nanargmin(self.clearance))


# --------------------------------------------------------------------------------------------
# The page
# --------------------------------------------------------------------------------------------

def frame_indices(n: int, max_frames: int, keep: Sequence[int] = ()) -> np.ndarray:
    """At most ``max_frames`` sample indices out of ``n``, evenly spread, always with the first, the
    last and those in ``keep`` (at most ``max_frames - 2`` of them) -> sorted ``(k,)`` int."""
    extra = sorted({int(i) for i in keep} - {0, n - 1})
    if max_frames < 2 + len(extra):
        raise InputError(f"max_frames: expected at least {2 + len(extra)} (the first, last and kept samples), got {max_frames}")
    if n <= max_frames:
        return np.arange(n)
    base = np.unique(np.round(np.linspace(0, n - 1, max_frames - len(extra))).astype(np.int64))
    return np.union1d(base, np.asarray(extra, dtype=np.int64))


def _nums(a: np.ndarray, decimals: int) -> list[float | int | None]:
    """A flat list of ``a`` rounded to ``decimals``; whole numbers as ints, non-finite as None."""
    out: list[float | int | None] = []
    for x in np.round(np.asarray(a, dtype=np.float64).ravel(), decimals).tolist():
        if not math.isfinite(x):
            out.append(None)
        elif x.is_integer():
            out.append(int(x))
        else:
            out.append(x)
    return out


def _labels(values: Sequence[str], idx: np.ndarray) -> dict[str, Any]:
    """Labels at ``idx`` as ``{"names": unique names, "idx": index per sample}``."""
    names: list[str] = []
    where: dict[str, int] = {}
    out = []
    for i in idx.tolist():
        s = values[i]
        if s not in where:
            where[s] = len(names)
            names.append(s)
        out.append(where[s])
    return {"names": names, "idx": out}


def _closed(F: np.ndarray) -> bool:
    """Whether faces ``(F, 3)`` form a closed, consistently wound surface (each directed edge once,
    with its reverse): its back faces can be culled."""
    if len(F) < 4:
        return False
    E = F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    n = int(F.max()) + 1
    key = E[:, 0] * n + E[:, 1]
    rev = E[:, 1] * n + E[:, 0]
    return len(np.unique(key)) == len(key) and bool(np.all(np.isin(rev, key)))


def _mesh_json(m: Mesh) -> dict[str, Any]:
    F = m.faces
    closed = _closed(F)
    if closed:  # outward winding wanted: a negative signed volume means the faces point inwards
        a, b, c = (m.vertices[F[:, k]] for k in range(3))
        if float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) < 0:
            F = F[:, ::-1]
    return {"name": m.name, "color": m.color, "closed": closed, "v": _nums(m.vertices * _MM, 1), "f": F.ravel().tolist()}


def _payload(view: ViewData, max_frames: int) -> dict[str, Any]:
    imin = view.min_index
    idx = frame_indices(len(view.t), max_frames, () if imin is None else (imin,))
    P = view.poses[idx]  # (k, M, 4, 4)
    rot = np.round(P[:, :, :3, :3].reshape(len(idx), -1, 9), 5)
    pos = np.round(P[:, :, :3, 3] * _MM, 1)
    poses = np.concatenate([rot, pos], axis=2) if P.shape[1] else np.zeros((len(idx), 0, 12))
    data: dict[str, Any] = {
        "title": view.title, "subtitle": view.subtitle, "nSamples": len(view.t),
        "static": [_mesh_json(m) for m in view.static], "moving": [_mesh_json(m) for m in view.moving],
        "t": _nums(view.t[idx], 5), "frames": idx.tolist(), "poses": _nums(poses, 5),
        "tool": _nums(view.tool[idx] * _MM, 1),
        "line": None if view.line is None else _nums(view.line * _MM, 1),
        "clearance": None, "minClearance": None, "minFrame": None, "minTime": None, "minPair": None,
        "closest": None if view.closest is None else _labels(view.closest, idx),
        "phases": None if view.phases is None else _labels(view.phases, idx),
        "tracking": None, "trackingMax": None, "trackingMaxTime": None, "trackingNote": view.tracking_note,
    }
    if view.tracking is not None:
        k = int(np.nanargmax(view.tracking))
        data.update(tracking=_nums(np.degrees(view.tracking[idx]), 4), trackingMax=round(math.degrees(float(view.tracking[k])), 4),
                    trackingMaxTime=round(float(view.t[k]), 5))
    if view.clearance is not None and imin is not None:
        cmin = view.min_clearance if view.min_clearance is not None else float(view.clearance[imin])
        data.update(clearance=_nums(view.clearance[idx] * _MM, 2), minClearance=round(cmin * _MM, 2),
                    minFrame=int(np.searchsorted(idx, imin)), minTime=round(float(view.t[imin]), 5),
                    minPair=None if view.closest is None else view.closest[imin])
    return data


def _script_safe(text: str) -> str:
    """JSON text safe inside ``<script>``: every ``<`` written ``\\u003c`` (so no ``</script`` or ``<!--``
    in a name can end the element; ``<`` occurs only inside JSON strings), likewise U+2028/U+2029."""
    return text.replace("<", "\\u003c").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def _escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


_GUARD = """(function () {
  var h = document.documentElement;
  h.setAttribute("data-view3d", "loading");
  function fail(m) { h.setAttribute("data-view3d", "error"); h.setAttribute("data-view3d-error", String(m).slice(0, 400)); }
  window.__view3dFail = fail;
  window.addEventListener("error", function (e) { fail((e.message || "error") + " (line " + (e.lineno || 0) + ")"); });
  window.addEventListener("unhandledrejection", function (e) { fail("unhandled rejection: " + e.reason); });
  var ce = console.error;
  console.error = function () { fail(Array.prototype.join.call(arguments, " ")); return ce.apply(console, arguments); };
})();"""

_CSS = """
*{box-sizing:border-box}
body{margin:0;font:13px/1.35 system-ui,-apple-system,"Segoe UI","DejaVu Sans",sans-serif;color:#1f2630;background:#eef1f5}
header{padding:7px 14px 5px;background:#fff;border-bottom:1px solid #d6dce4;overflow-wrap:anywhere}
header h1{font-size:16px;margin:0;font-weight:600}
header p{margin:2px 0 0;color:#4a5563;white-space:pre-wrap}
#main{display:flex;height:400px}
#view{position:relative;flex:1;min-width:0;overflow:hidden}
#c3d{display:block;width:100%;height:100%;cursor:grab;touch-action:none}
#side{width:230px;flex:none;overflow:auto;background:#fff;border-left:1px solid #d6dce4;padding:4px 8px;font-size:12px}
#side summary{font-weight:600;color:#4a5563;cursor:pointer;margin:3px 0}
#info{font-variant-numeric:tabular-nums;overflow-wrap:anywhere;margin-bottom:4px}
#info b{font-weight:600}
#info .dim{color:#7a8594}
#legend .h{font-weight:600;color:#4a5563;margin:4px 0 2px}
#legend .i{display:flex;align-items:center;gap:6px;cursor:pointer;user-select:none;overflow-wrap:anywhere}
#legend .i.off{opacity:.35}
#legend .s{width:13px;height:13px;border-radius:3px;border:1px solid rgba(0,0,0,.25);flex:none}
#legend .ln{width:16px;height:0;border-top:3px solid;flex:none}
#axes{position:absolute;left:4px;bottom:2px;width:150px;height:80px;pointer-events:none}
#nogl{display:none;position:absolute;top:40%;left:0;right:0;text-align:center;color:#7a8594}
#hint{position:absolute;bottom:4px;right:8px;color:#7a8594;font-size:11px;pointer-events:none}
#tip{position:absolute;display:none;background:#1f2630;color:#fff;padding:2px 6px;border-radius:4px;font-size:12px;
 pointer-events:none;white-space:nowrap}
#controls{display:flex;align-items:center;gap:10px;padding:6px 14px;background:#fff;border-top:1px solid #d6dce4;
 border-bottom:1px solid #d6dce4}
#controls button{font:inherit;min-width:70px;padding:3px 10px;border:1px solid #aab4c2;border-radius:5px;background:#f6f8fb;cursor:pointer}
#controls button:disabled{opacity:.5;cursor:default}
#slider{flex:1}
#tlabel{font-variant-numeric:tabular-nums;min-width:140px;text-align:right}
#chartwrap,#chartwrap2{background:#fff;padding:4px 8px 2px}
#chart{display:block;width:100%;height:170px;cursor:crosshair}
#chart2{display:block;width:100%;height:150px;cursor:crosshair}
"""


def _asset(name: str) -> str:
    """The text of ``planner/output/<name>``, checked to be safe inside ``<script>``."""
    js = resources.files("planner.output").joinpath(name).read_text(encoding="utf-8")
    if "</script" in js.lower() or "<!--" in js:
        raise RuntimeError(f"planner/output/{name} must not contain '</script' or '<!--'")
    return js


def render_html(view: ViewData, *, max_frames: int = 400) -> str:
    """The whole page for ``view``: one HTML document with its data (JSON) and scripts inlined
    (three.js once, ~560 kB, then our own).

    At most ``max_frames`` time samples are kept for the slider (always the first, the last and the
    one of least clearance); lengths are rounded to 0.1 mm, rotations to 1e-5, times to 10 µs."""
    if not isinstance(view, ViewData):
        raise InputError(f"view: expected a ViewData, got {type(view).__name__}")
    if isinstance(max_frames, bool) or not isinstance(max_frames, (int, np.integer)):
        raise InputError(f"max_frames: expected an integer, got {max_frames!r}")
    data = _script_safe(json.dumps(_payload(view, int(max_frames)), separators=(",", ":"), ensure_ascii=False, allow_nan=False))
    title = _escape(view.title or "motion")
    return "\n".join([
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{title}</title>",
        f"<script>{_GUARD}</script>",
        f"<style>{_CSS}</style>",
        "</head><body>",
        f'<header><h1 id="title">{title}</h1><p id="subtitle">{_escape(view.subtitle)}</p></header>',
        '<div id="main"><div id="view"><canvas id="c3d"></canvas><canvas id="axes"></canvas>'
        '<div id="nogl">This browser gives the page no WebGL: the 3-D view cannot be drawn (the chart and values below still work).</div>'
        '<div id="tip"></div><div id="hint">drag: turn · shift/right-drag: pan · wheel: zoom · double-click: reset</div></div>'
        '<div id="side"><details open><summary>Now</summary><div id="info"></div></details>'
        '<details open><summary>Bodies (click: show / hide)</summary><div id="legend"></div></details></div></div>',
        '<div id="controls"><button id="play" type="button">▶ Play</button>'
        '<select id="speed" title="playback speed"><option value="0.25">¼×</option><option value="0.5">½×</option>'
        '<option value="1" selected>1×</option><option value="2">2×</option><option value="4">4×</option></select>'
        '<input id="slider" type="range" min="0" max="0" step="1" value="0"><span id="tlabel"></span></div>',
        '<div id="chartwrap"><canvas id="chart"></canvas></div>',
        '<div id="chartwrap2" class="chartwrap"><canvas id="chart2" class="chart"></canvas></div>',
        f'<script type="application/json" id="view3d-data">{data}</script>',
        f"<script>{_asset(_THREE)}</script>",
        "<script>" + "\n".join(_asset(a) for a in _ASSETS) + "</script>",
        "</body></html>",
        "",
    ])


def write_html(path: str | os.PathLike[str], view: ViewData, *, max_frames: int = 400) -> Path:
    """Write :func:`render_html` to ``path`` atomically (a temporary file in the same directory,
    then ``os.replace``) -> the path."""
    html = render_html(view, max_frames=max_frames)
    out = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent if str(out.parent) else ".")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(html)
        os.chmod(tmp, 0o644)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return out


# --------------------------------------------------------------------------------------------
# Stand-in arm geometry
# --------------------------------------------------------------------------------------------

def _z_to(d: np.ndarray) -> np.ndarray:
    """A rotation ``(3, 3)`` taking +z to the unit vector ``d``."""
    z = d / np.linalg.norm(d)
    a = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(a, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def skeleton_points(arm: "Kinematics") -> np.ndarray:
    """How far ``(7,)`` [m] :func:`arm_meshes` slides each of frames 0..6's origins along its own z
    axis (which keeps the point on the joint axis it lies on, rigid in the frames the joint joins): 0
    for every frame of an arm whose DH links are its size; for a calibrated arm's (its DH links longer
    in all than ten times the path through the axes' near points,
    :attr:`~robot.model.kinematics.Kinematics.near_points`, as its collision bodies judge it), each
    origin beyond the arm's reach from the base goes to the point of its axis nearest the previous
    frame's point, as the nominal arm's DH table would put it for exactly parallel axes."""
    F0 = arm.link_frames(np.zeros((1, 6)))[0]
    legs = float(np.linalg.norm(np.diff(arm.near_points[0], axis=0), axis=1).sum())
    slide = np.zeros(7)
    if float(np.hypot(arm.dh.a, arm.dh.d).sum()) <= 10.0 * legs + 1e-9:
        return slide
    base, prev = F0[0, :3, 3], F0[0, :3, 3]
    for k in range(1, 7):
        o, z = F0[k, :3, 3], F0[k, :3, 2]
        if float(np.linalg.norm(o - base)) > arm.reach:
            slide[k] = float((prev - o) @ z)
        prev = o + slide[k] * z
    return slide


def arm_meshes(arm: "Kinematics", q: np.ndarray, radius: float = 0.05) -> tuple[tuple[Mesh, ...], np.ndarray]:
    """Stand-in link geometry of ``arm`` over joint vectors ``q (N, 6)`` (or ``(6,)``) [rad].

    One capsule of ``radius`` [m] per non-zero-length segment between consecutive origins of the
    arm's frames 0..6 (:meth:`robot.kinematics.Kinematics.link_frames`): the segment from origin
    ``i`` to origin ``i+1`` is rigid in frame ``i+1`` (origin ``i`` lies on joint ``i+1``'s axis), so
    it becomes mesh ``link{i+1}`` in that frame. Plus a base plate in frame 0 and, when the tool frame
    is offset from frame 6, a thinner ``tool`` capsule in frame 6. A calibrated arm's origins that
    lie out beyond its reach (the feet of nearly parallel axes' common normals, hundreds of metres
    away) are slid along their z axes near the arm first (:func:`skeleton_points`).

    Returns the meshes (each in its own frame) and their poses ``(N, n_meshes, 4, 4)`` (world_from_body).
    """

    if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not 0 < radius < math.inf:
        raise InputError(f"radius: expected a positive length [m], got {radius!r}")
    Q = np.asarray(q, dtype=np.float64)
    Q = _finite(Q, "q", (6,), ndim=2 if Q.ndim != 1 else 1).reshape(-1, 6)
    if len(Q) == 0:
        raise InputError("q: expected at least one joint vector")
    F = arm.link_frames(Q)  # (N, 7, 4, 4) world poses of frames 0..6
    F0 = F[0]
    slide = skeleton_points(arm)
    tol = 1e-9 * (1.0 + float(np.abs(F0[:, :3, 3]).max()))
    segs = []  # (name, far end in its frame [m], frame index): the segment runs from the frame's point to the far end
    for i in range(6):
        near = F0[i, :3, 3] + slide[i] * F0[i, :3, 2]  # frame i's point (on joint i+1's axis), in the world
        a = np.linalg.solve(F0[i + 1], np.append(near, 1.0))[:3] - [0.0, 0.0, slide[i + 1]]  # from frame i+1's point
        if np.linalg.norm(a) > tol:
            segs.append((f"link{i + 1}", a, i + 1, slide[i + 1]))
    base = Shape.cylinder(1.7 * radius, 2.2 * radius, name="base").to_trimesh(32)
    meshes = [Mesh.from_trimesh("base", base, BASE_COLOR)]
    frames = [0]
    tool = np.asarray(arm.tool, dtype=np.float64)[:3, 3]
    if np.linalg.norm(tool - [0.0, 0.0, slide[6]]) > tol:
        segs.append(("tool", tool - [0.0, 0.0, slide[6]], 6, slide[6]))
    for k, (name, a, frame, s) in enumerate(segs):
        r = 0.5 * radius if name == "tool" else radius * 0.9**k  # tapered: no two caps coincide
        pose = np.eye(4)
        pose[:3, :3] = _z_to(a)
        pose[:3, 3] = 0.5 * a + [0.0, 0.0, s]
        m = Shape.capsule(r, float(np.linalg.norm(a)), pose, name=name).to_trimesh(20)
        meshes.append(Mesh.from_trimesh(name, m, BASE_COLOR if name == "tool" else ARM_COLORS[k % len(ARM_COLORS)]))
        frames.append(frame)
    return tuple(meshes), np.ascontiguousarray(F[:, frames])
