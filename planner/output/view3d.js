// ftplan's 3-D motion view (planner/view3d.py inlines this script into the page).
// A 2-D canvas renderer: flat-shaded triangles in painter's order, an orbit camera, a time
// slider and a clearance chart. Data: the JSON block #view3d-data, lengths in mm, times in s.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("view3d-data").textContent);
  var html = document.documentElement;
  var $ = function (id) { return document.getElementById(id); };
  var cv = $("c3d"), ctx = cv.getContext("2d");
  var chart = $("chart"), cctx = chart.getContext("2d");
  var slider = $("slider"), playBtn = $("play"), speedSel = $("speed");
  var nF = D.t.length, nM = D.moving.length;
  var FONT = "system-ui, -apple-system, 'Segoe UI', 'DejaVu Sans', sans-serif";

  // ------------------------------------------------------------------ colours
  var probe = document.createElement("canvas").getContext("2d");
  function rgbOf(css, fallback) {
    probe.fillStyle = fallback || "#888888";
    probe.fillStyle = css;
    var s = probe.fillStyle;
    if (s[0] === "#") return [parseInt(s.substr(1, 2), 16), parseInt(s.substr(3, 2), 16), parseInt(s.substr(5, 2), 16)];
    var m = s.match(/[\d.]+/g) || ["136", "136", "136"];
    return [+m[0], +m[1], +m[2]];
  }
  var PHASE_COLORS = { nominal: "#5470c6", stop: "#d9534f", line: "#2f9e44", approach: "#e67700", free: "#8e44ad",
    hold: "#868e96", retreat: "#1098ad" };
  var EXTRA_COLORS = ["#1098ad", "#c2255c", "#5c940d", "#a61e4d", "#364fc7", "#d9480f"];
  var phaseNames = D.phases ? D.phases.names : [];
  var phaseColor = phaseNames.map(function (n, i) {
    return PHASE_COLORS[n.toLowerCase()] || EXTRA_COLORS[i % EXTRA_COLORS.length];
  });
  var TOOL_PATH = "#3b5bdb", LINE = "#111827", MARKER = "#e03131";

  // ------------------------------------------------------------------ meshes
  // Large triangles are split (same plane, same shade) so that sorting by centroid depth orders
  // them well against small ones.
  function prepMesh(m, limit) {
    var v = m.v.slice(), f = m.f.slice(), out = [], budget = 6000;
    var stack = [];
    for (var i = f.length - 3; i >= 0; i -= 3) stack.push([f[i], f[i + 1], f[i + 2]]);
    function len2(a, b) {
      var dx = v[3 * a] - v[3 * b], dy = v[3 * a + 1] - v[3 * b + 1], dz = v[3 * a + 2] - v[3 * b + 2];
      return dx * dx + dy * dy + dz * dz;
    }
    while (stack.length) {
      var t = stack.pop(), a = t[0], b = t[1], c = t[2];
      var ab = len2(a, b), bc = len2(b, c), ca = len2(c, a), mx = Math.max(ab, bc, ca);
      if (mx > limit * limit && budget > 0) {
        budget--;
        var p, q, r;  // split edge p-q, r the opposite vertex
        if (mx === ab) { p = a; q = b; r = c; } else if (mx === bc) { p = b; q = c; r = a; } else { p = c; q = a; r = b; }
        var k = v.length / 3;
        v.push((v[3 * p] + v[3 * q]) / 2, (v[3 * p + 1] + v[3 * q + 1]) / 2, (v[3 * p + 2] + v[3 * q + 2]) / 2);
        stack.push([p, k, r], [k, q, r]);
      } else out.push(a, b, c);
    }
    return { name: m.name, rgb: rgbOf(m.color), css: m.color, closed: !!m.closed, v: new Float64Array(v),
      f: new Int32Array(out), w: new Float64Array(v.length), visible: true };
  }

  // scene bounds (mm): static meshes, every moving mesh over every frame, the tool path and the line
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity], fitPts = [];
  function grow(x, y, z) {
    fitPts.push(x, y, z);
    if (x < lo[0]) lo[0] = x; if (y < lo[1]) lo[1] = y; if (z < lo[2]) lo[2] = z;
    if (x > hi[0]) hi[0] = x; if (y > hi[1]) hi[1] = y; if (z > hi[2]) hi[2] = z;
  }
  function pose(fi, mi) { var o = (fi * nM + mi) * 12; return D.poses.slice(o, o + 12); }
  function apply(P, x, y, z) {
    return [P[0] * x + P[1] * y + P[2] * z + P[9], P[3] * x + P[4] * y + P[5] * z + P[10], P[6] * x + P[7] * y + P[8] * z + P[11]];
  }
  D.static.forEach(function (m) {
    var step = Math.max(3, 3 * Math.floor(m.v.length / 3 / 400));
    for (var i = 0; i < m.v.length; i += 3) {
      var x = m.v[i], y = m.v[i + 1], z = m.v[i + 2];
      if (i % step === 0) grow(x, y, z);
      else { lo[0] = Math.min(lo[0], x); lo[1] = Math.min(lo[1], y); lo[2] = Math.min(lo[2], z); hi[0] = Math.max(hi[0], x); hi[1] = Math.max(hi[1], y); hi[2] = Math.max(hi[2], z); }
    }
  });
  var stride = Math.max(1, Math.floor(nF / 40));
  D.moving.forEach(function (m, mi) {
    var step = Math.max(3, 3 * Math.floor(m.v.length / 3 / 200));
    var fs = [];
    for (var fi = 0; fi < nF; fi += stride) fs.push(fi);
    fs.push(nF - 1);
    fs.forEach(function (fi) {
      var P = pose(fi, mi);
      for (var i = 0; i < m.v.length; i += step) { var w = apply(P, m.v[i], m.v[i + 1], m.v[i + 2]); grow(w[0], w[1], w[2]); }
    });
  });
  for (var i = 0; i < D.tool.length; i += 3) grow(D.tool[i], D.tool[i + 1], D.tool[i + 2]);
  if (D.line) for (i = 0; i < D.line.length; i += 3) grow(D.line[i], D.line[i + 1], D.line[i + 2]);
  if (!isFinite(lo[0])) { lo = [-500, -500, -500]; hi = [500, 500, 500]; }
  var center = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  var radius = Math.max(50, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  var split = radius / 12;
  var statics = D.static.map(function (m) { return prepMesh(m, split); });
  var movers = D.moving.map(function (m) { return prepMesh(m, split); });

  // floor grid under the scene, spacing a round number of mm
  function niceStep(span, n) {
    var raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / p;
    return p * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
  }
  var gstep = niceStep(2 * radius, 12), gm = 0.25 * radius;
  var gz = lo[2] - 0.02 * radius;
  var gx0 = Math.floor((lo[0] - gm) / gstep) * gstep, gx1 = Math.ceil((hi[0] + gm) / gstep) * gstep;
  var gy0 = Math.floor((lo[1] - gm) / gstep) * gstep, gy1 = Math.ceil((hi[1] + gm) / gstep) * gstep;

  // ------------------------------------------------------------------ camera
  var FOV = 35 * Math.PI / 180;
  var cam = {};
  var AZ0 = -55, EL0 = 24;
  // the camera refits itself (e.g. when the window is resized) until the user moves it
  function resetCam() {
    cam.az = AZ0 * Math.PI / 180; cam.el = EL0 * Math.PI / 180;
    cam.auto = true; cam.zoom = 1;
    fit(1);
  }
  // aim at the middle of the scene's points as seen from (az, el) and back off until they all fit
  function fit(zoom) {
    cam.target = center.slice(); cam.dist = radius / Math.sin(FOV / 2);
    basis();
    var n = fitPts.length / 3, i, x, y, z, minR = Infinity, maxR = -Infinity, minU = Infinity, maxU = -Infinity;
    if (!n) return;
    for (i = 0; i < 3 * n; i += 3) {
      x = fitPts[i] - center[0]; y = fitPts[i + 1] - center[1]; z = fitPts[i + 2] - center[2];
      var r = x * R[0] + y * R[1] + z * R[2], u = x * U[0] + y * U[1] + z * U[2];
      if (r < minR) minR = r; if (r > maxR) maxR = r; if (u < minU) minU = u; if (u > maxU) maxU = u;
    }
    var cr = (minR + maxR) / 2, cu = (minU + maxU) / 2;
    for (i = 0; i < 3; i++) cam.target[i] = center[i] + cr * R[i] + cu * U[i];
    var hw = 0.44 * W, hh = 0.43 * H, need = 0;
    for (i = 0; i < 3 * n; i += 3) {
      x = fitPts[i] - cam.target[0]; y = fitPts[i + 1] - cam.target[1]; z = fitPts[i + 2] - cam.target[2];
      var rr = Math.abs(x * R[0] + y * R[1] + z * R[2]), uu = Math.abs(x * U[0] + y * U[1] + z * U[2]), ff = x * Fw[0] + y * Fw[1] + z * Fw[2];
      need = Math.max(need, rr * fpx / hw - ff, uu * fpx / hh - ff);  // depth = dist + ff
    }
    cam.dist = Math.max(need, 0.2 * radius) / (zoom || 1);
    cam.zoom = zoom || 1;
  }
  var W = 800, H = 500, DPR = 1, eye, R, U, Fw, fpx;
  function basis() {
    var ce = Math.cos(cam.el);
    var d = [ce * Math.cos(cam.az), ce * Math.sin(cam.az), Math.sin(cam.el)];
    eye = [cam.target[0] + cam.dist * d[0], cam.target[1] + cam.dist * d[1], cam.target[2] + cam.dist * d[2]];
    Fw = [-d[0], -d[1], -d[2]];
    R = [-Math.sin(cam.az), Math.cos(cam.az), 0];  // forward × z, normalised
    U = [R[1] * Fw[2] - R[2] * Fw[1], R[2] * Fw[0] - R[0] * Fw[2], R[0] * Fw[1] - R[1] * Fw[0]];
    fpx = (Math.min(W, H * 1.25) / 2) / Math.tan(FOV / 2);
  }
  var NEAR = 1;
  // world (mm) -> [sx, sy, depth]
  function proj(x, y, z) {
    var dx = x - eye[0], dy = y - eye[1], dz = z - eye[2];
    var zc = dx * Fw[0] + dy * Fw[1] + dz * Fw[2];
    var s = fpx / Math.max(zc, NEAR);
    return [W / 2 + (dx * R[0] + dy * R[1] + dz * R[2]) * s, H / 2 - (dx * U[0] + dy * U[1] + dz * U[2]) * s, zc];
  }

  // ------------------------------------------------------------------ state
  var frame = 0, playing = false, playT = 0, lastTs = null, pending = false;
  var prims = [];  // drawn triangles, in drawing order (for the tooltip)
  var hidden = {};

  function curPose(mi) { return pose(frame, mi); }

  // ------------------------------------------------------------------ 3-D drawing
  function shadeCss(rgb, k) {
    return "rgb(" + Math.min(255, Math.round(rgb[0] * k)) + "," + Math.min(255, Math.round(rgb[1] * k)) + "," +
      Math.min(255, Math.round(rgb[2] * k)) + ")";
  }
  function draw3d() {
    basis();
    ctx.setTransform(DPR, 0, 0, DPR, 0, 0);
    var g = ctx.createLinearGradient(0, 0, 0, H);
    g.addColorStop(0, "#fbfcfe"); g.addColorStop(1, "#e3e8ef");
    ctx.fillStyle = g; ctx.fillRect(0, 0, W, H);
    // light: from the upper left, a little behind the viewer
    var L = [-0.45 * R[0] + 0.7 * U[0] - 0.55 * Fw[0], -0.45 * R[1] + 0.7 * U[1] - 0.55 * Fw[1], -0.45 * R[2] + 0.7 * U[2] - 0.55 * Fw[2]];
    var ln = Math.hypot(L[0], L[1], L[2]); L = [L[0] / ln, L[1] / ln, L[2] / ln];
    drawGrid();
    var list = [];
    function addMesh(m, P) {
      if (!m.visible) return;
      var v = m.v, w = m.w, n = v.length, i;
      for (i = 0; i < n; i += 3) {
        var x = v[i], y = v[i + 1], z = v[i + 2];
        if (P) { var q = apply(P, x, y, z); x = q[0]; y = q[1]; z = q[2]; }
        w[i] = x; w[i + 1] = y; w[i + 2] = z;
      }
      var f = m.f;
      for (i = 0; i < f.length; i += 3) {
        var a = 3 * f[i], b = 3 * f[i + 1], c = 3 * f[i + 2];
        var ux = w[b] - w[a], uy = w[b + 1] - w[a + 1], uz = w[b + 2] - w[a + 2];
        var vx = w[c] - w[a], vy = w[c + 1] - w[a + 1], vz = w[c + 2] - w[a + 2];
        var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        var nl = Math.hypot(nx, ny, nz);
        if (!(nl > 0)) continue;
        nx /= nl; ny /= nl; nz /= nl;
        var cx = (w[a] + w[b] + w[c]) / 3, cy = (w[a + 1] + w[b + 1] + w[c + 1]) / 3, cz = (w[a + 2] + w[b + 2] + w[c + 2]) / 3;
        var toEye = nx * (eye[0] - cx) + ny * (eye[1] - cy) + nz * (eye[2] - cz);
        if (m.closed && toEye < 0) continue;
        if (toEye < 0) { nx = -nx; ny = -ny; nz = -nz; }
        var pa = proj(w[a], w[a + 1], w[a + 2]), pb = proj(w[b], w[b + 1], w[b + 2]), pc = proj(w[c], w[c + 1], w[c + 2]);
        if (pa[2] < NEAR || pb[2] < NEAR || pc[2] < NEAR) continue;
        var lam = nx * L[0] + ny * L[1] + nz * L[2];
        var k = 0.5 + 0.45 * Math.max(0, lam) + 0.15 * Math.max(0, -(nx * Fw[0] + ny * Fw[1] + nz * Fw[2]));
        list.push({ d: (pa[2] + pb[2] + pc[2]) / 3, t: 0, p: [pa[0], pa[1], pb[0], pb[1], pc[0], pc[1]], col: shadeCss(m.rgb, k), m: m });
      }
    }
    statics.forEach(function (m) { addMesh(m, null); });
    movers.forEach(function (m, mi) { addMesh(m, curPose(mi)); });
    // polylines join the sort as segments
    function addLine(pts, color, width, dash, colorAt) {
      for (var i = 0; i + 5 < pts.length; i += 3) {
        var a = proj(pts[i], pts[i + 1], pts[i + 2]), b = proj(pts[i + 3], pts[i + 4], pts[i + 5]);
        if (a[2] < NEAR || b[2] < NEAR) continue;
        list.push({ d: (a[2] + b[2]) / 2 - 2, t: 1, p: [a[0], a[1], b[0], b[1]], col: colorAt ? colorAt(i / 3) : color, w: width, dash: dash });
      }
    }
    if (D.line && !hidden.__line) addLine(D.line, LINE, 2, [7, 5]);
    if (!hidden.__path) {
      addLine(D.tool, TOOL_PATH, 2.5, null, D.phases ? function (j) { return phaseColor[D.phases.idx[j + 1]]; } : null);
    }
    list.sort(function (p, q) { return q.d - p.d; });
    prims = [];
    ctx.lineJoin = "round"; ctx.lineCap = "round";
    for (var i = 0; i < list.length; i++) {
      var e = list[i], p = e.p;
      ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(p[2], p[3]);
      if (e.t === 0) {
        ctx.lineTo(p[4], p[5]); ctx.closePath();
        ctx.fillStyle = e.col; ctx.strokeStyle = e.col; ctx.lineWidth = 0.6;
        ctx.fill(); ctx.stroke();
        prims.push(e);
      } else {
        ctx.strokeStyle = e.col; ctx.lineWidth = e.w; ctx.setLineDash(e.dash || []);
        ctx.stroke(); ctx.setLineDash([]);
      }
    }
    // start / end of the tool path and the tool now (always on top)
    var nT = D.tool.length / 3;
    if (!hidden.__path && nT > 1) {
      var s = proj(D.tool[0], D.tool[1], D.tool[2]), e2 = proj(D.tool[3 * nT - 3], D.tool[3 * nT - 2], D.tool[3 * nT - 1]);
      dot(s, 4, "#fff", TOOL_PATH); dot(e2, 4, TOOL_PATH, "#fff");
    }
    if (!hidden.__tool) {
      var tp = proj(D.tool[3 * frame], D.tool[3 * frame + 1], D.tool[3 * frame + 2]);
      if (tp[2] >= NEAR) { dot(tp, 7, "rgba(224,49,49,0.25)", null); dot(tp, 4.5, MARKER, "#fff"); }
    }
    if (!hidden.__path) {  // the path once more, faintly, over everything: its hidden parts stay visible
      ctx.globalAlpha = 0.28; ctx.lineWidth = 2; ctx.strokeStyle = TOOL_PATH;
      for (i = 0; i + 5 < D.tool.length; i += 3) {
        var a = proj(D.tool[i], D.tool[i + 1], D.tool[i + 2]), b = proj(D.tool[i + 3], D.tool[i + 4], D.tool[i + 5]);
        if (a[2] < NEAR || b[2] < NEAR) continue;
        if (D.phases) ctx.strokeStyle = phaseColor[D.phases.idx[i / 3 + 1]];
        ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      }
      ctx.globalAlpha = 1;
    }
    drawAxes();
  }
  function dot(p, r, fill, stroke) {
    ctx.beginPath(); ctx.arc(p[0], p[1], r, 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
  }
  function drawGrid() {
    ctx.lineWidth = 1;
    for (var x = gx0; x <= gx1 + 1e-6; x += gstep) seg([x, gy0, gz], [x, gy1, gz], Math.abs(x) < 1e-6 ? "rgba(80,90,110,0.45)" : "rgba(80,90,110,0.16)");
    for (var y = gy0; y <= gy1 + 1e-6; y += gstep) seg([gx0, y, gz], [gx1, y, gz], Math.abs(y) < 1e-6 ? "rgba(80,90,110,0.45)" : "rgba(80,90,110,0.16)");
  }
  function seg(a, b, col) {
    var p = proj(a[0], a[1], a[2]), q = proj(b[0], b[1], b[2]);
    if (p[2] < NEAR || q[2] < NEAR) return;
    ctx.strokeStyle = col; ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
  }
  function drawAxes() {  // orientation triad, bottom left
    var ox = 44, oy = H - 44, s = 26, ax = [[1, 0, 0, "#d9480f", "x"], [0, 1, 0, "#2b8a3e", "y"], [0, 0, 1, "#1c7ed6", "z"]];
    ax.sort(function (a, b) { return (a[0] * Fw[0] + a[1] * Fw[1] + a[2] * Fw[2]) < (b[0] * Fw[0] + b[1] * Fw[1] + b[2] * Fw[2]) ? 1 : -1; });
    ctx.font = "bold 11px " + FONT; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    ax.forEach(function (a) {
      var dx = a[0] * R[0] + a[1] * R[1] + a[2] * R[2], dy = -(a[0] * U[0] + a[1] * U[1] + a[2] * U[2]);
      ctx.strokeStyle = a[3]; ctx.lineWidth = 2.5; ctx.beginPath(); ctx.moveTo(ox, oy); ctx.lineTo(ox + s * dx, oy + s * dy); ctx.stroke();
      ctx.fillStyle = a[3]; ctx.fillText(a[4], ox + (s + 9) * dx, oy + (s + 9) * dy);
    });
    ctx.fillStyle = "#7a8594"; ctx.font = "11px " + FONT; ctx.textAlign = "left"; ctx.textBaseline = "alphabetic";
    ctx.fillText("grid " + fmtLen(gstep), 84, H - 10);
  }
  function fmtLen(mm) { return mm >= 1000 && mm % 1000 === 0 ? mm / 1000 + " m" : mm + " mm"; }

  // ------------------------------------------------------------------ clearance chart
  var CH = { l: 58, r: 14, t: 12, b: 30 }, cx0 = 0, cx1 = 1, cy0 = 0, cy1 = 1;
  var hasChart = !!D.clearance;
  if (hasChart) {
    (function () {
      var vals = D.clearance.filter(function (v) { return v !== null; });
      var a = Math.min.apply(null, vals.concat([D.minClearance])), b = Math.max.apply(null, vals.concat([D.minClearance]));
      if (a > 0 && a < 0.35 * b) a = 0;
      var pad = (b - a) * 0.08 || Math.max(1, Math.abs(a) * 0.1);
      cy0 = a - pad; cy1 = b + pad;
      cx0 = D.t[0]; cx1 = D.t[nF - 1];
      if (!(cx1 > cx0)) { cx0 -= 0.5; cx1 += 0.5; }
    })();
  } else { $("chartwrap").style.display = "none"; }
  var CW = 800, CHh = 170;
  function X(t) { return CH.l + (t - cx0) / (cx1 - cx0) * (CW - CH.l - CH.r); }
  function Y(v) { return CHh - CH.b - (v - cy0) / (cy1 - cy0) * (CHh - CH.t - CH.b); }
  function ticks(a, b, n) { var s = niceStep(b - a, n), out = []; for (var x = Math.ceil(a / s) * s; x <= b + 1e-9 * s; x += s) out.push(+x.toFixed(10)); return out; }
  function fmtNum(x, step) { var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9)); return x.toFixed(Math.min(d, 6)); }
  function drawChart() {
    if (!hasChart) return;
    var c = cctx, i;
    c.setTransform(DPR, 0, 0, DPR, 0, 0);
    c.fillStyle = "#fff"; c.fillRect(0, 0, CW, CHh);
    var x0 = CH.l, x1 = CW - CH.r, y0 = CH.t, y1 = CHh - CH.b;
    // phase bands
    if (D.phases) {
      var start = 0;
      for (i = 1; i <= nF; i++) {
        if (i === nF || D.phases.idx[i] !== D.phases.idx[start]) {
          var ta = start === 0 ? cx0 : (D.t[start - 1] + D.t[start]) / 2, tb = i === nF ? cx1 : (D.t[i - 1] + D.t[i]) / 2;
          var col = phaseColor[D.phases.idx[start]];
          c.globalAlpha = 0.13; c.fillStyle = col; c.fillRect(X(ta), y0, X(tb) - X(ta), y1 - y0); c.globalAlpha = 1;
          var name = phaseNames[D.phases.idx[start]];
          c.font = "11px " + FONT; c.textAlign = "left"; c.textBaseline = "top";
          if (X(tb) - X(ta) > c.measureText(name).width + 8) { c.fillStyle = col; c.fillText(name, X(ta) + 4, y0 + 3); }
          start = i;
        }
      }
    }
    // axes and grid
    c.strokeStyle = "#e6e9ee"; c.lineWidth = 1; c.font = "11px " + FONT; c.fillStyle = "#4a5563";
    var ys = ticks(cy0, cy1, 4), ystep = ys.length > 1 ? ys[1] - ys[0] : 1;
    c.textAlign = "right"; c.textBaseline = "middle";
    ys.forEach(function (v) { var y = Math.round(Y(v)) + 0.5; c.beginPath(); c.moveTo(x0, y); c.lineTo(x1, y); c.stroke(); c.fillText(fmtNum(v, ystep), x0 - 6, y); });
    var xs = ticks(cx0, cx1, 8), xstep = xs.length > 1 ? xs[1] - xs[0] : 1;
    c.textAlign = "center"; c.textBaseline = "top";
    xs.forEach(function (t) { var x = Math.round(X(t)) + 0.5; c.beginPath(); c.moveTo(x, y0); c.lineTo(x, y1); c.stroke(); c.fillText(fmtNum(t, xstep), x, y1 + 5); });
    c.strokeStyle = "#9aa5b4"; c.strokeRect(x0 + 0.5, y0 + 0.5, x1 - x0, y1 - y0);
    c.textAlign = "right"; c.fillText("t [s]", x1, y1 + 17);
    c.save(); c.translate(13, (y0 + y1) / 2); c.rotate(-Math.PI / 2); c.textAlign = "center"; c.textBaseline = "middle";
    c.fillText("clearance [mm]", 0, 0); c.restore();
    if (cy0 < 0 && cy1 > 0) { c.strokeStyle = "#e03131"; c.lineWidth = 1; c.beginPath(); c.moveTo(x0, Y(0)); c.lineTo(x1, Y(0)); c.stroke(); }
    // the series
    c.save(); c.beginPath(); c.rect(x0, y0, x1 - x0, y1 - y0); c.clip();
    c.strokeStyle = "#1c3f95"; c.lineWidth = 1.8; c.lineJoin = "round"; c.beginPath();
    var pen = false;
    for (i = 0; i < nF; i++) {
      var v = D.clearance[i];
      if (v === null) { pen = false; continue; }
      if (pen) c.lineTo(X(D.t[i]), Y(v)); else c.moveTo(X(D.t[i]), Y(v));
      pen = true;
    }
    c.stroke();
    if (nF === 1 && D.clearance[0] !== null) { c.fillStyle = "#1c3f95"; c.beginPath(); c.arc(X(D.t[0]), Y(D.clearance[0]), 3, 0, 7); c.fill(); }
    // the minimum
    var ym = Y(D.minClearance);
    c.strokeStyle = "#c92a2a"; c.setLineDash([5, 4]); c.lineWidth = 1.2; c.beginPath(); c.moveTo(x0, ym); c.lineTo(x1, ym); c.stroke(); c.setLineDash([]);
    var xm = X(D.minTime);
    c.fillStyle = "#c92a2a"; c.beginPath(); c.arc(xm, ym, 4, 0, 7); c.fill();
    // label of the minimum, kept inside the plot
    var lab = "min " + D.minClearance.toFixed(1) + " mm at " + D.minTime.toFixed(3) + " s" + (D.minPair ? " (" + D.minPair + ")" : "");
    c.font = "600 11px " + FONT; var lw = c.measureText(lab).width;
    var lx = Math.min(Math.max(xm + 8, x0 + 4), x1 - lw - 4), above = ym - y0 > 20, ly = above ? ym - 6 : ym + 14;
    c.fillStyle = "rgba(255,255,255,0.85)"; c.fillRect(lx - 3, ly - 11, lw + 6, 14);
    c.fillStyle = "#c92a2a"; c.textAlign = "left"; c.textBaseline = "alphabetic"; c.fillText(lab, lx, ly);
    // the cursor
    var xc = X(D.t[frame]);
    c.strokeStyle = "#e03131"; c.lineWidth = 1.5; c.beginPath(); c.moveTo(xc, y0); c.lineTo(xc, y1); c.stroke();
    if (D.clearance[frame] !== null) { c.fillStyle = "#fff"; c.strokeStyle = "#e03131"; c.beginPath(); c.arc(xc, Y(D.clearance[frame]), 3.5, 0, 7); c.fill(); c.stroke(); }
    c.restore();
  }

  // ------------------------------------------------------------------ text, legend
  function fmtT(t) { return t.toFixed(3) + " s"; }
  function label(obj, j) { return obj ? obj.names[obj.idx[j]] : null; }
  function updateText() {
    var t = D.t[frame], parts = ["<b>t</b> = " + fmtT(t) + " <span style='color:#7a8594'>/ " + fmtT(D.t[nF - 1]) + "</span>"];
    var ph = label(D.phases, frame);
    if (ph !== null) parts.push("<b>phase</b>: <span style='color:" + phaseColor[D.phases.idx[frame]] + ";font-weight:600'>" + esc(ph) + "</span>");
    if (D.clearance) {
      var c = D.clearance[frame];
      parts.push("<b>clearance</b>: " + (c === null ? "—" : c.toFixed(1) + " mm"));
    }
    var pr = label(D.closest, frame);
    if (pr !== null) parts.push("<b>closest</b>: " + esc(pr));
    var i = 3 * frame;
    parts.push("<b>tool</b>: (" + D.tool[i].toFixed(1) + ", " + D.tool[i + 1].toFixed(1) + ", " + D.tool[i + 2].toFixed(1) + ") mm");
    if (D.minClearance !== null) parts.push("<b>min clearance</b>: " + D.minClearance.toFixed(1) + " mm at " + fmtT(D.minTime) + (D.minPair ? " (" + esc(D.minPair) + ")" : ""));
    $("info").innerHTML = parts.join("<br>");
    $("tlabel").textContent = fmtT(t) + " (" + (frame + 1) + "/" + nF + ")";
  }
  function esc(s) { return String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;"); }
  function buildLegend() {
    var el = $("legend"), rows = [];
    function item(key, swatch, text) {
      var d = document.createElement("div"); d.className = "i"; d.title = "click: show / hide";
      d.innerHTML = swatch + "<span>" + esc(text) + "</span>";
      d.addEventListener("click", function () { toggle(key); d.classList.toggle("off"); });
      rows.push(d);
    }
    function head(t) { var d = document.createElement("div"); d.className = "h"; d.textContent = t; rows.push(d); }
    function sw(rgb) { return "<span class='s' style='background:rgb(" + rgb.join(",") + ")'></span>"; }
    if (statics.length) { head("Scene"); statics.forEach(function (m, i) { item("s" + i, sw(m.rgb), m.name); }); }
    if (movers.length) { head("Arm"); movers.forEach(function (m, i) { item("m" + i, sw(m.rgb), m.name); }); }
    head("Motion");
    if (D.phases) {
      phaseNames.forEach(function (n, i) { item("__path", "<span class='ln' style='border-color:" + phaseColor[i] + "'></span>", "tool path: " + n); });
    } else item("__path", "<span class='ln' style='border-color:" + TOOL_PATH + "'></span>", "tool path");
    if (D.line) item("__line", "<span class='ln' style='border-color:" + LINE + ";border-top-style:dashed'></span>", "straight line");
    item("__tool", "<span class='s' style='background:" + MARKER + ";border-radius:50%'></span>", "tool now");
    rows.forEach(function (r) { el.appendChild(r); });
  }
  function toggle(key) {
    if (key[0] === "s" || key[0] === "m") { var m = (key[0] === "s" ? statics : movers)[+key.substr(1)]; m.visible = !m.visible; }
    else hidden[key] = !hidden[key];
    request();
  }

  // ------------------------------------------------------------------ sizing, events
  function resize() {
    DPR = window.devicePixelRatio || 1;
    var head = $("view").getBoundingClientRect().top + window.scrollY;
    var rest = $("controls").offsetHeight + (hasChart ? 182 : 0);
    W = Math.max(320, $("view").clientWidth);
    H = Math.max(320, Math.floor(window.innerHeight - head - rest));
    cv.width = Math.round(W * DPR); cv.height = Math.round(H * DPR); cv.style.height = H + "px";
    if (hasChart) { CW = Math.max(320, chart.clientWidth); chart.width = Math.round(CW * DPR); chart.height = Math.round(CHh * DPR); }
  }
  function drawAll() { pending = false; draw3d(); drawChart(); updateText(); }
  function request() { if (!pending) { pending = true; window.requestAnimationFrame(drawAll); } }
  function setFrame(k) { frame = Math.max(0, Math.min(nF - 1, k)); slider.value = String(frame); request(); }
  function frameAt(t) {  // the sample nearest time t
    var best = 0;
    for (var i = 1; i < nF; i++) if (Math.abs(D.t[i] - t) < Math.abs(D.t[best] - t)) best = i;
    return best;
  }
  slider.max = String(nF - 1);
  slider.addEventListener("input", function () { stop(); setFrame(+slider.value); });
  if (nF < 2) { playBtn.disabled = true; slider.disabled = true; }
  function stop() { playing = false; playBtn.textContent = "▶ Play"; }
  playBtn.addEventListener("click", function () {
    if (playing) { stop(); return; }
    if (frame >= nF - 1) frame = 0;
    playing = true; playT = D.t[frame]; lastTs = null; playBtn.textContent = "❚❚ Pause";
    window.requestAnimationFrame(tick);
  });
  function tick(ts) {
    if (!playing) return;
    if (lastTs !== null) playT += (ts - lastTs) / 1000 * (+speedSel.value || 1);
    lastTs = ts;
    var k = frame;
    while (k + 1 < nF && D.t[k + 1] <= playT) k++;
    setFrame(k);
    if (k >= nF - 1) { stop(); return; }
    window.requestAnimationFrame(tick);
  }
  document.addEventListener("keydown", function (e) {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); playBtn.click(); }
  });

  var drag = null;
  function capture(el, e) { try { el.setPointerCapture(e.pointerId); } catch (err) { /* not an active pointer */ } }
  cv.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  cv.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 };
    capture(cv, e); cv.style.cursor = "grabbing"; $("tip").style.display = "none";
  });
  cv.addEventListener("pointermove", function (e) {
    if (!drag) { hover(e); return; }
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y; drag.x = e.clientX; drag.y = e.clientY;
    cam.auto = false;
    if (drag.pan) {
      var s = cam.dist / fpx;
      for (var i = 0; i < 3; i++) cam.target[i] += (-dx * R[i] + dy * U[i]) * s;
    } else {
      cam.az -= dx * 0.008;
      cam.el = Math.max(-1.5, Math.min(1.5, cam.el + dy * 0.008));
    }
    request();
  });
  function endDrag() { drag = null; cv.style.cursor = "grab"; }
  cv.addEventListener("pointerup", endDrag);
  cv.addEventListener("pointercancel", endDrag);
  cv.addEventListener("wheel", function (e) {
    e.preventDefault();
    cam.auto = false;
    cam.dist = Math.max(radius * 0.05, Math.min(radius * 40, cam.dist * Math.exp(e.deltaY * 0.0012)));
    request();
  }, { passive: false });
  cv.addEventListener("dblclick", function () { resetCam(); request(); });
  cv.addEventListener("pointerleave", function () { $("tip").style.display = "none"; });
  function inTri(p, x, y) {
    var d1 = (x - p[2]) * (p[1] - p[3]) - (p[0] - p[2]) * (y - p[3]);
    var d2 = (x - p[4]) * (p[3] - p[5]) - (p[2] - p[4]) * (y - p[5]);
    var d3 = (x - p[0]) * (p[5] - p[1]) - (p[4] - p[0]) * (y - p[1]);
    return !((d1 < 0 || d2 < 0 || d3 < 0) && (d1 > 0 || d2 > 0 || d3 > 0));
  }
  function hover(e) {
    var r = cv.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top, tip = $("tip");
    for (var i = prims.length - 1; i >= 0; i--) {
      if (inTri(prims[i].p, x, y)) {
        tip.textContent = prims[i].m.name; tip.style.display = "block";
        tip.style.left = (x + 12) + "px"; tip.style.top = (y + 10) + "px"; return;
      }
    }
    tip.style.display = "none";
  }
  function chartSeek(e) {
    var r = chart.getBoundingClientRect(), x = e.clientX - r.left;
    stop(); setFrame(frameAt(cx0 + (x - CH.l) / (CW - CH.l - CH.r) * (cx1 - cx0)));
  }
  var chartDrag = false;
  chart.addEventListener("pointerdown", function (e) { chartDrag = true; capture(chart, e); chartSeek(e); });
  chart.addEventListener("pointermove", function (e) { if (chartDrag) chartSeek(e); });
  chart.addEventListener("pointerup", function () { chartDrag = false; });
  window.addEventListener("resize", function () { resize(); if (cam.auto) fit(cam.zoom); request(); });

  // #t=<s>&az=<deg>&el=<deg>&zoom=<factor>
  function readHash() {
    var h = (window.location.hash || "").replace(/^#/, ""), kv = {};
    h.split(/[&;]/).forEach(function (p) { var q = p.split("="); if (q.length === 2) kv[q[0]] = parseFloat(q[1]); });
    if (isFinite(kv.az)) cam.az = kv.az * Math.PI / 180;
    if (isFinite(kv.el)) cam.el = Math.max(-1.5, Math.min(1.5, kv.el * Math.PI / 180));
    if (isFinite(kv.az) || isFinite(kv.el) || isFinite(kv.zoom)) fit(isFinite(kv.zoom) && kv.zoom > 0 ? kv.zoom : 1);
    if (isFinite(kv.t)) { stop(); frame = frameAt(kv.t); slider.value = String(frame); }
  }
  window.addEventListener("hashchange", function () { readHash(); request(); });

  buildLegend();
  resize();
  resetCam();
  readHash();
  drawAll();  // the first draw is synchronous: a DOM dump right after load sees it done
  if (html.getAttribute("data-view3d") !== "error") html.setAttribute("data-view3d", "ok");
})();
