// ftplan's 3-D motion view, part 2 of 2 (planner/output/view3d.py inlines it after three.js and
// view3d_chart.js). The scene is drawn by three.js (WebGL: depth-tested, lit); the camera orbits
// with three.js's OrbitControls. Data: the JSON block #view3d-data, lengths in mm, times in s.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("view3d-data").textContent);
  var html = document.documentElement;
  var $ = function (id) { return document.getElementById(id); };
  var cv = $("c3d"), slider = $("slider"), playBtn = $("play"), speedSel = $("speed");
  var nF = D.t.length, nM = D.moving.length;
  var FONT = "system-ui, -apple-system, 'Segoe UI', 'DejaVu Sans', sans-serif";

  // ------------------------------------------------------------------ colours
  var PHASE_COLORS = { nominal: "#5470c6", stop: "#d9534f", line: "#2f9e44", approach: "#e67700", free: "#8e44ad",
    hold: "#868e96", retreat: "#1098ad", transfer: "#0b7285" };
  var EXTRA_COLORS = ["#1098ad", "#c2255c", "#5c940d", "#a61e4d", "#364fc7", "#d9480f"];
  var phaseNames = D.phases ? D.phases.names : [];
  var phaseColor = phaseNames.map(function (n, i) {
    return PHASE_COLORS[n.toLowerCase()] || EXTRA_COLORS[i % EXTRA_COLORS.length];
  });
  var TOOL_PATH = "#3b5bdb", LINE = "#111827", MARKER = "#e03131";
  var probe = document.createElement("canvas").getContext("2d");
  function cssOf(css) { probe.fillStyle = "#888888"; probe.fillStyle = css; return probe.fillStyle; }

  // ------------------------------------------------------------------ scene bounds (mm)
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity], fitPts = [];
  function grow(x, y, z, keep) {
    if (keep) fitPts.push(x, y, z);
    if (x < lo[0]) lo[0] = x; if (y < lo[1]) lo[1] = y; if (z < lo[2]) lo[2] = z;
    if (x > hi[0]) hi[0] = x; if (y > hi[1]) hi[1] = y; if (z > hi[2]) hi[2] = z;
  }
  function pose(fi, mi) { var o = (fi * nM + mi) * 12; return D.poses.slice(o, o + 12); }
  function apply(P, x, y, z) {
    return [P[0] * x + P[1] * y + P[2] * z + P[9], P[3] * x + P[4] * y + P[5] * z + P[10], P[6] * x + P[7] * y + P[8] * z + P[11]];
  }
  D.static.forEach(function (m) {
    var step = Math.max(3, 3 * Math.floor(m.v.length / 3 / 400));
    for (var i = 0; i < m.v.length; i += 3) grow(m.v[i], m.v[i + 1], m.v[i + 2], i % step === 0);
  });
  var stride = Math.max(1, Math.floor(nF / 40));
  D.moving.forEach(function (m, mi) {
    var step = Math.max(3, 3 * Math.floor(m.v.length / 3 / 200)), fs = [];
    for (var fi = 0; fi < nF; fi += stride) fs.push(fi);
    fs.push(nF - 1);
    fs.forEach(function (fi) {
      var P = pose(fi, mi);
      for (var i = 0; i < m.v.length; i += step) { var w = apply(P, m.v[i], m.v[i + 1], m.v[i + 2]); grow(w[0], w[1], w[2], true); }
    });
  });
  var i;
  for (i = 0; i < D.tool.length; i += 3) grow(D.tool[i], D.tool[i + 1], D.tool[i + 2], true);
  if (D.line) for (i = 0; i < D.line.length; i += 3) grow(D.line[i], D.line[i + 1], D.line[i + 2], true);
  if (!isFinite(lo[0])) { lo = [-500, -500, -500]; hi = [500, 500, 500]; }
  var center = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  var radius = Math.max(50, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  var gstep = FtplanChart.niceStep(2 * radius, 12);

  // ------------------------------------------------------------------ state
  var frame = 0, playing = false, playT = 0, lastTs = null, pending = false;
  var chart = FtplanChart(D, $("chart"), { font: FONT, phaseColor: phaseColor, height: 170 });
  if (!chart.has) $("chartwrap").style.display = "none";
  var track = FtplanChart(D, $("chart2"), { font: FONT, phaseColor: phaseColor, height: 150, series: {
    values: D.tracking, mark: D.trackingMax, markTime: D.trackingMaxTime, markPair: D.trackingNote,
    label: "tool attitude error [°]", word: "max", unit: "°", zero: false } });
  if (!track.has) $("chartwrap2").style.display = "none";
  var G = null;  // the 3-D part (null without WebGL): {draw(frame), resize(W, H), ...}
  var W = 800, H = 500;

  // ------------------------------------------------------------------ meshes
  // Normals per face corner, averaged over the faces round the vertex that bend less than ~35°
  // from this face: curved shapes look smooth, edges of boxes stay sharp. -> non-indexed arrays.
  function creased(v, f) {
    var nV = v.length / 3, nT = f.length / 3, fn = new Float32Array(3 * nT), cnt = new Int32Array(nV + 1), k, j;
    for (k = 0; k < nT; k++) {
      var a = 3 * f[3 * k], b = 3 * f[3 * k + 1], c = 3 * f[3 * k + 2];
      var ux = v[b] - v[a], uy = v[b + 1] - v[a + 1], uz = v[b + 2] - v[a + 2], wx = v[c] - v[a], wy = v[c + 1] - v[a + 1], wz = v[c + 2] - v[a + 2];
      var nx = uy * wz - uz * wy, ny = uz * wx - ux * wz, nz = ux * wy - uy * wx, l = Math.hypot(nx, ny, nz) || 1;
      fn[3 * k] = nx / l; fn[3 * k + 1] = ny / l; fn[3 * k + 2] = nz / l;
      for (j = 0; j < 3; j++) cnt[f[3 * k + j] + 1]++;
    }
    for (k = 0; k < nV; k++) cnt[k + 1] += cnt[k];
    var fill = cnt.slice(0, nV), inc = new Int32Array(3 * nT);
    for (k = 0; k < 3 * nT; k++) inc[fill[f[k]]++] = (k / 3) | 0;
    var pos = new Float32Array(9 * nT), nor = new Float32Array(9 * nT), COS = Math.cos(35 * Math.PI / 180);
    for (k = 0; k < 3 * nT; k++) {
      var t = (k / 3) | 0, vi = f[k], sx = 0, sy = 0, sz = 0;
      for (j = cnt[vi]; j < cnt[vi + 1]; j++) {
        var g = inc[j];
        if (fn[3 * g] * fn[3 * t] + fn[3 * g + 1] * fn[3 * t + 1] + fn[3 * g + 2] * fn[3 * t + 2] >= COS) {
          sx += fn[3 * g]; sy += fn[3 * g + 1]; sz += fn[3 * g + 2];
        }
      }
      var sl = Math.hypot(sx, sy, sz) || 1;
      pos[3 * k] = v[3 * vi]; pos[3 * k + 1] = v[3 * vi + 1]; pos[3 * k + 2] = v[3 * vi + 2];
      nor[3 * k] = sx / sl; nor[3 * k + 1] = sy / sl; nor[3 * k + 2] = sz / sl;
    }
    return { pos: pos, nor: nor };
  }
  function makeMesh(m, moving) {
    var g = new THREE.BufferGeometry(), a = creased(m.v, m.f);
    g.setAttribute("position", new THREE.BufferAttribute(a.pos, 3));
    g.setAttribute("normal", new THREE.BufferAttribute(a.nor, 3));
    g.computeBoundingSphere();
    var mat = new THREE.MeshStandardMaterial({ color: new THREE.Color(cssOf(m.color)), roughness: 0.62, metalness: 0.05,
      side: m.closed ? THREE.FrontSide : THREE.DoubleSide });
    var mesh = new THREE.Mesh(g, mat);
    mesh.name = m.name;
    if (moving) mesh.matrixAutoUpdate = false;
    return { name: m.name, css: cssOf(m.color), mesh: mesh };
  }

  // ------------------------------------------------------------------ lines and markers
  function lineOf(pts, colors, width, opts) {
    var g = new THREE.LineGeometry();
    g.setPositions(pts);
    if (colors) g.setColors(colors);
    var mat = new THREE.LineMaterial(Object.assign({ color: colors ? 0xffffff : new THREE.Color(opts.color), linewidth: width,
      vertexColors: !!colors, worldUnits: false }, opts.material || {}));
    var l = new THREE.Line2(g, mat);
    if (mat.dashed) l.computeLineDistances();
    l.renderOrder = opts.order || 0;
    return l;
  }
  function pathColors() {  // per tool-path vertex: the colour of the phase of the segment that ends there
    var out = [], c = new THREE.Color();
    for (var j = 0; j < nF; j++) {
      c.set(D.phases ? phaseColor[D.phases.idx[Math.min(j, nF - 1)]] : TOOL_PATH);
      out.push(c.r, c.g, c.b);
    }
    return out;
  }
  function dot(color, r, order) {
    var m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12), new THREE.MeshBasicMaterial({ color: new THREE.Color(color),
      depthTest: false, transparent: true }));
    m.renderOrder = order;
    return m;
  }
  function gridOf() {  // a floor grid under the scene, spacing a round number of mm; darker axes through 0
    var gm = 0.25 * radius, gz = lo[2] - 0.02 * radius, pts = [], cols = [], a, c;
    var x0 = Math.floor((lo[0] - gm) / gstep) * gstep, x1 = Math.ceil((hi[0] + gm) / gstep) * gstep;
    var y0 = Math.floor((lo[1] - gm) / gstep) * gstep, y1 = Math.ceil((hi[1] + gm) / gstep) * gstep;
    function seg(p, q, axis) { pts.push(p[0], p[1], p[2], q[0], q[1], q[2]); c = axis ? 0.55 : 0.82; cols.push(c, c, c + 0.03, c, c, c + 0.03); }
    for (a = x0; a <= x1 + 1e-6; a += gstep) seg([a, y0, gz], [a, y1, gz], Math.abs(a) < 1e-6);
    for (a = y0; a <= y1 + 1e-6; a += gstep) seg([x0, a, gz], [x1, a, gz], Math.abs(a) < 1e-6);
    var g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.Float32BufferAttribute(pts, 3));
    g.setAttribute("color", new THREE.Float32BufferAttribute(cols, 3));
    return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: true }));
  }

  // ------------------------------------------------------------------ the 3-D part
  function webglOk() {
    try { var c = document.createElement("canvas"); return !!(window.WebGL2RenderingContext && c.getContext("webgl2")); }
    catch (e) { return false; }
  }
  function make3d() {
    var renderer = new THREE.WebGLRenderer({ canvas: cv, antialias: true, preserveDrawingBuffer: true });
    renderer.setClearColor(0xf3f5f9, 1);
    var scene = new THREE.Scene();
    var camera = new THREE.PerspectiveCamera(35, 1.6, radius / 200, radius * 400);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
    var sun = new THREE.DirectionalLight(0xffffff, 1.7);
    camera.add(sun); sun.position.set(-0.5, 0.8, 0.4); sun.target.position.set(0, 0, -1); camera.add(sun.target);
    scene.add(camera);
    scene.add(gridOf());
    var statics = D.static.map(function (m) { return makeMesh(m, false); });
    var movers = D.moving.map(function (m) { return makeMesh(m, true); });
    statics.concat(movers).forEach(function (b) { scene.add(b.mesh); });
    var marks = { path: [], line: null, tool: null };
    if (nF > 1) {
      var pts = D.tool.slice(), cols = pathColors();
      marks.path.push(lineOf(pts, cols, 3, { order: 1 }));
      marks.path.push(lineOf(pts, cols, 2, { order: 5, material: { depthTest: false, transparent: true, opacity: 0.3 } }));
      var s = dot("#ffffff", radius / 140, 6), e = dot(TOOL_PATH, radius / 140, 6);
      s.position.set(D.tool[0], D.tool[1], D.tool[2]); e.position.set(D.tool[3 * nF - 3], D.tool[3 * nF - 2], D.tool[3 * nF - 1]);
      marks.path.push(s, e);
    }
    if (D.line) marks.line = lineOf(D.line.slice(), null, 2, { color: LINE, order: 2, material: { dashed: true, dashSize: radius / 40, gapSize: radius / 60 } });
    marks.tool = new THREE.Group();
    marks.tool.add(dot(MARKER, radius / 110, 8));
    var halo = dot(MARKER, radius / 60, 7); halo.material.opacity = 0.25; marks.tool.add(halo);
    marks.path.concat([marks.line, marks.tool]).forEach(function (o) { if (o) scene.add(o); });
    var controls = new THREE.OrbitControls(camera, cv);
    controls.zoomSpeed = 1.2; controls.minDistance = radius * 0.05; controls.maxDistance = radius * 40;
    return { renderer: renderer, scene: scene, camera: camera, controls: controls, statics: statics, movers: movers, marks: marks,
      auto: true, zoom: 1 };
  }

  // camera: az/el [rad] about +z, distance fitted so that every point of the scene shows
  var AZ0 = -55 * Math.PI / 180, EL0 = 24 * Math.PI / 180;
  function basis(az, el) {
    var ce = Math.cos(el), d = [ce * Math.cos(az), ce * Math.sin(az), Math.sin(el)];
    var R = [-Math.sin(az), Math.cos(az), 0], Fw = [-d[0], -d[1], -d[2]];
    var U = [R[1] * Fw[2] - R[2] * Fw[1], R[2] * Fw[0] - R[0] * Fw[2], R[0] * Fw[1] - R[1] * Fw[0]];
    return { d: d, R: R, U: U, Fw: Fw };
  }
  function fit(az, el, zoom) {
    var B = basis(az, el), R = B.R, U = B.U, n = fitPts.length / 3, k, x, y, z, target = center.slice();
    var minR = Infinity, maxR = -Infinity, minU = Infinity, maxU = -Infinity, need = 0;
    for (k = 0; k < 3 * n; k += 3) {
      x = fitPts[k] - center[0]; y = fitPts[k + 1] - center[1]; z = fitPts[k + 2] - center[2];
      var r = x * R[0] + y * R[1] + z * R[2], u = x * U[0] + y * U[1] + z * U[2];
      minR = Math.min(minR, r); maxR = Math.max(maxR, r); minU = Math.min(minU, u); maxU = Math.max(maxU, u);
    }
    if (n) for (k = 0; k < 3; k++) target[k] = center[k] + (minR + maxR) / 2 * R[k] + (minU + maxU) / 2 * U[k];
    var fpx = (H / 2) / Math.tan(G.camera.fov * Math.PI / 360), hw = 0.45 * W, hh = 0.44 * H;
    for (k = 0; k < 3 * n; k += 3) {
      x = fitPts[k] - target[0]; y = fitPts[k + 1] - target[1]; z = fitPts[k + 2] - target[2];
      var rr = Math.abs(x * R[0] + y * R[1] + z * R[2]), uu = Math.abs(x * U[0] + y * U[1] + z * U[2]), ff = x * B.Fw[0] + y * B.Fw[1] + z * B.Fw[2];
      need = Math.max(need, rr * fpx / hw - ff, uu * fpx / hh - ff);
    }
    var dist = Math.max(need, 0.2 * radius) / (zoom || 1);
    G.zoom = zoom || 1;
    G.controls.target.set(target[0], target[1], target[2]);
    G.camera.position.set(target[0] + dist * B.d[0], target[1] + dist * B.d[1], target[2] + dist * B.d[2]);
    G.controls.update();
  }
  function view() {  // the camera's az, el [rad] now
    var o = G.camera.position.clone().sub(G.controls.target), r = o.length() || 1;
    return { az: Math.atan2(o.y, o.x), el: Math.asin(Math.max(-1, Math.min(1, o.z / r))) };
  }
  function resetCam() { G.auto = true; fit(AZ0, EL0, 1); }

  function draw3d() {
    for (var mi = 0; mi < nM; mi++) {
      var P = pose(frame, mi), m = G.movers[mi].mesh;
      m.matrix.set(P[0], P[1], P[2], P[9], P[3], P[4], P[5], P[10], P[6], P[7], P[8], P[11], 0, 0, 0, 1);
      m.matrixWorldNeedsUpdate = true;
    }
    G.marks.tool.position.set(D.tool[3 * frame], D.tool[3 * frame + 1], D.tool[3 * frame + 2]);
    G.renderer.render(G.scene, G.camera);
    drawAxes();
  }
  function drawAxes() {  // orientation triad and the grid's spacing, bottom left
    var c = $("axes"), x = c.getContext("2d"), dpr = window.devicePixelRatio || 1, v = view(), B = basis(v.az, v.el);
    c.width = Math.round(150 * dpr); c.height = Math.round(80 * dpr);
    x.setTransform(dpr, 0, 0, dpr, 0, 0); x.clearRect(0, 0, 150, 80);
    var ox = 36, oy = 44, s = 24, ax = [[1, 0, 0, "#d9480f", "x"], [0, 1, 0, "#2b8a3e", "y"], [0, 0, 1, "#1c7ed6", "z"]];
    function dotF(a) { return a[0] * B.Fw[0] + a[1] * B.Fw[1] + a[2] * B.Fw[2]; }
    ax.sort(function (a, b) { return dotF(b) - dotF(a); });
    x.font = "bold 11px " + FONT; x.textAlign = "center"; x.textBaseline = "middle";
    ax.forEach(function (a) {
      var dx = a[0] * B.R[0] + a[1] * B.R[1] + a[2] * B.R[2], dy = -(a[0] * B.U[0] + a[1] * B.U[1] + a[2] * B.U[2]);
      x.strokeStyle = a[3]; x.lineWidth = 2.5; x.beginPath(); x.moveTo(ox, oy); x.lineTo(ox + s * dx, oy + s * dy); x.stroke();
      x.fillStyle = a[3]; x.fillText(a[4], ox + (s + 9) * dx, oy + (s + 9) * dy);
    });
    x.fillStyle = "#7a8594"; x.font = "11px " + FONT; x.textAlign = "left"; x.textBaseline = "alphabetic";
    x.fillText("grid " + (gstep >= 1000 && gstep % 1000 === 0 ? gstep / 1000 + " m" : gstep + " mm"), 74, 74);
  }

  // ------------------------------------------------------------------ text, legend
  function fmtT(t) { return t.toFixed(3) + " s"; }
  function label(obj, j) { return obj ? obj.names[obj.idx[j]] : null; }
  function esc(s) { return String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;"); }
  function updateText() {
    var t = D.t[frame], parts = ["<b>t</b> = " + fmtT(t) + " <span class='dim'>/ " + fmtT(D.t[nF - 1]) + "</span>"];
    var ph = label(D.phases, frame);
    if (ph !== null) parts.push("<b>phase</b>: <span style='color:" + phaseColor[D.phases.idx[frame]] + ";font-weight:600'>" + esc(ph) + "</span>");
    if (D.clearance) {
      var c = D.clearance[frame];
      parts.push("<b>clearance</b>: " + (c === null ? "—" : c.toFixed(1) + " mm"));
    }
    var pr = label(D.closest, frame);
    if (pr !== null) parts.push("<b>closest</b>: " + esc(pr));
    var k = 3 * frame;
    parts.push("<b>tool</b>: (" + D.tool[k].toFixed(1) + ", " + D.tool[k + 1].toFixed(1) + ", " + D.tool[k + 2].toFixed(1) + ") mm");
    if (D.minClearance !== null) parts.push("<b>min clearance</b>: " + D.minClearance.toFixed(1) + " mm at " + fmtT(D.minTime) + (D.minPair ? " (" + esc(D.minPair) + ")" : ""));
    $("info").innerHTML = parts.join("<br>");
    $("tlabel").textContent = fmtT(t) + " (" + (frame + 1) + "/" + nF + ")";
  }
  function buildLegend() {
    var el = $("legend"), rows = [];
    function item(key, swatch, text) {
      var d = document.createElement("div"); d.className = "i"; d.title = "click: show / hide";
      d.innerHTML = swatch + "<span>" + esc(text) + "</span>";
      d.addEventListener("click", function () { toggle(key); d.classList.toggle("off"); });
      rows.push(d);
    }
    function head(t) { var d = document.createElement("div"); d.className = "h"; d.textContent = t; rows.push(d); }
    function sw(css) { return "<span class='s' style='background:" + css + "'></span>"; }
    if (D.static.length) { head("Scene"); D.static.forEach(function (m, k) { item("s" + k, sw(cssOf(m.color)), m.name); }); }
    if (nM) { head("Arm"); D.moving.forEach(function (m, k) { item("m" + k, sw(cssOf(m.color)), m.name); }); }
    head("Motion");
    if (D.phases) {
      phaseNames.forEach(function (n, k) { item("__path", "<span class='ln' style='border-color:" + phaseColor[k] + "'></span>", "tool path: " + n); });
    } else item("__path", "<span class='ln' style='border-color:" + TOOL_PATH + "'></span>", "tool path");
    if (D.line) item("__line", "<span class='ln' style='border-color:" + LINE + ";border-top-style:dashed'></span>", "straight line");
    item("__tool", "<span class='s' style='background:" + MARKER + ";border-radius:50%'></span>", "tool now");
    rows.forEach(function (r) { el.appendChild(r); });
  }
  function toggle(key) {
    if (!G) return;
    var objs = key[0] === "s" ? [G.statics[+key.substr(1)].mesh] : key[0] === "m" ? [G.movers[+key.substr(1)].mesh]
      : key === "__path" ? G.marks.path : key === "__line" ? [G.marks.line] : [G.marks.tool];
    objs.forEach(function (o) { if (o) o.visible = !o.visible; });
    request();
  }

  // ------------------------------------------------------------------ sizing, events
  function resize() {
    var head = $("main").getBoundingClientRect().top + window.scrollY;
    var rest = $("controls").offsetHeight + (chart.has ? 182 : 0) + (track.has ? 162 : 0);
    W = Math.max(240, $("view").clientWidth);
    H = Math.max(300, Math.floor(window.innerHeight - head - rest));
    $("main").style.height = H + "px";
    chart.resize(); track.resize();
    if (!G) return;
    G.renderer.setPixelRatio(window.devicePixelRatio || 1);
    G.renderer.setSize(W, H, false);
    G.camera.aspect = W / H; G.camera.updateProjectionMatrix();
    G.scene.traverse(function (o) { if (o.material && o.material.resolution) o.material.resolution.set(W, H); });
  }
  function drawAll() { pending = false; if (G) draw3d(); chart.draw(frame); track.draw(frame); updateText(); }
  function request() { if (!pending) { pending = true; window.requestAnimationFrame(drawAll); } }
  function setFrame(k) { frame = Math.max(0, Math.min(nF - 1, k)); slider.value = String(frame); request(); }
  function frameAt(t) {  // the sample nearest time t
    var best = 0;
    for (var k = 1; k < nF; k++) if (Math.abs(D.t[k] - t) < Math.abs(D.t[best] - t)) best = k;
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
  function capture(el, e) { try { el.setPointerCapture(e.pointerId); } catch (err) { /* not an active pointer */ } }
  function pickerEvents() {  // the tooltip: the name of the body under the pointer (three.js's Raycaster)
    var ray = new THREE.Raycaster(), ndc = new THREE.Vector2(), tip = $("tip"), down = false;
    var bodies = G.statics.concat(G.movers).map(function (b) { return b.mesh; });
    cv.addEventListener("pointerdown", function () { down = true; tip.style.display = "none"; });
    cv.addEventListener("pointerup", function () { down = false; });
    cv.addEventListener("pointerleave", function () { tip.style.display = "none"; });
    cv.addEventListener("pointermove", function (e) {
      if (down) return;
      var r = cv.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
      ndc.set(x / r.width * 2 - 1, -(y / r.height) * 2 + 1);
      ray.setFromCamera(ndc, G.camera);
      var hit = ray.intersectObjects(bodies.filter(function (m) { return m.visible; }), false)[0];
      if (!hit) { tip.style.display = "none"; return; }
      tip.textContent = hit.object.name; tip.style.display = "block";
      tip.style.left = (x + 12) + "px"; tip.style.top = (y + 10) + "px";
    });
    cv.addEventListener("contextmenu", function (e) { e.preventDefault(); });
    cv.addEventListener("dblclick", function () { resetCam(); request(); });
    G.controls.addEventListener("start", function () { G.auto = false; });
    G.controls.addEventListener("change", request);
  }
  [[chart, $("chart")], [track, $("chart2")]].forEach(function (pair) {  // click or drag on a chart: seek
    var ch = pair[0], el = pair[1], drag = false;
    function seek(e) { var r = el.getBoundingClientRect(); stop(); setFrame(frameAt(ch.timeAt(e.clientX - r.left))); }
    el.addEventListener("pointerdown", function (e) { drag = true; capture(el, e); seek(e); });
    el.addEventListener("pointermove", function (e) { if (drag) seek(e); });
    el.addEventListener("pointerup", function () { drag = false; });
  });
  window.addEventListener("resize", function () { resize(); if (G && G.auto) { var v = view(); fit(v.az, v.el, G.zoom); } request(); });

  // #t=<s>&az=<deg>&el=<deg>&zoom=<factor>
  function readHash() {
    var h = (window.location.hash || "").replace(/^#/, ""), kv = {};
    h.split(/[&;]/).forEach(function (p) { var q = p.split("="); if (q.length === 2) kv[q[0]] = parseFloat(q[1]); });
    if (G && (isFinite(kv.az) || isFinite(kv.el) || isFinite(kv.zoom))) {
      var v = view(), az = isFinite(kv.az) ? kv.az * Math.PI / 180 : v.az;
      var el = isFinite(kv.el) ? Math.max(-1.5, Math.min(1.5, kv.el * Math.PI / 180)) : v.el;
      fit(az, el, isFinite(kv.zoom) && kv.zoom > 0 ? kv.zoom : 1);
    }
    if (isFinite(kv.t)) { stop(); frame = frameAt(kv.t); slider.value = String(frame); }
  }
  window.addEventListener("hashchange", function () { readHash(); request(); });

  buildLegend();
  if (webglOk()) {
    G = make3d();
    // OrbitControls captures the pointer on pointerdown; a synthetic event's pointer (a test's) cannot be captured
    var setCap = cv.setPointerCapture, relCap = cv.releasePointerCapture;
    cv.setPointerCapture = function (id) { try { setCap.call(cv, id); } catch (err) { /* not an active pointer */ } };
    cv.releasePointerCapture = function (id) { try { relCap.call(cv, id); } catch (err) { /* not an active pointer */ } };
    pickerEvents();
  } else {
    $("nogl").style.display = "block";
    html.setAttribute("data-view3d-webgl", "none");
  }
  resize();
  if (G) resetCam();
  readHash();
  drawAll();  // the first draw is synchronous: a DOM dump right after load sees it done
  if (html.getAttribute("data-view3d") !== "error") html.setAttribute("data-view3d", "ok");
})();
