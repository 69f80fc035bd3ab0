// ftplan's 3-D motion view, part 1 of 2 (planner/output/view3d.py inlines both into one script):
// the charts under the 3-D view (the clearance; the simulated tracking error), drawn on a 2-D canvas.
// Lengths in mm, angles in degrees, times in s.
// Defines the global FtplanChart(D, canvas, style) -> {has, resize(), draw(frame), timeAt(x)}, and
// FtplanChart.niceStep(span, n).
var FtplanChart = (function () {
  "use strict";

  // a round step (1, 2, 5 × 10^k) that cuts `span` into about `n` parts
  function niceStep(span, n) {
    var raw = span / n, p = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / p;
    return p * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
  }
  function ticks(a, b, n) {
    var s = niceStep(b - a, n), out = [];
    for (var x = Math.ceil(a / s) * s; x <= b + 1e-9 * s; x += s) out.push(+x.toFixed(10));
    return out;
  }
  function fmtNum(x, step) { var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9)); return x.toFixed(Math.min(d, 6)); }

  // style: {font, phaseColor: [css per phase name], height [px], series}; series (default: the clearance):
  // {values: one per frame or null, mark, markTime, markPair, label, word ("min"/"max"), unit, zero}
  function FtplanChart(D, canvas, style) {
    var S = style.series || { values: D.clearance, mark: D.minClearance, markTime: D.minTime, markPair: D.minPair,
                              label: "clearance [mm]", word: "min", unit: "mm", zero: true };
    var nF = D.t.length, has = !!S.values, c = canvas.getContext("2d");
    var M = { l: 58, r: 14, t: 12, b: 30 }, W = 800, H = style.height || 170, DPR = 1;
    var cx0 = 0, cx1 = 1, cy0 = 0, cy1 = 1, FONT = style.font, phaseColor = style.phaseColor;
    var phaseNames = D.phases ? D.phases.names : [];
    if (has) {
      var vals = S.values.filter(function (v) { return v !== null; });
      var a = Math.min.apply(null, vals.concat([S.mark])), b = Math.max.apply(null, vals.concat([S.mark]));
      if (a > 0 && a < 0.35 * b) a = 0;
      var pad = (b - a) * 0.08 || Math.max(1, Math.abs(a) * 0.1);
      cy0 = a - pad; cy1 = b + pad;
      cx0 = D.t[0]; cx1 = D.t[nF - 1];
      if (!(cx1 > cx0)) { cx0 -= 0.5; cx1 += 0.5; }
    }
    function X(t) { return M.l + (t - cx0) / (cx1 - cx0) * (W - M.l - M.r); }
    function Y(v) { return H - M.b - (v - cy0) / (cy1 - cy0) * (H - M.t - M.b); }

    function resize() {
      if (!has) return;
      DPR = window.devicePixelRatio || 1;
      W = Math.max(320, canvas.clientWidth);
      canvas.width = Math.round(W * DPR); canvas.height = Math.round(H * DPR);
    }
    function bands(y0, y1) {  // the phases as coloured bands, named where the name fits
      var start = 0;
      for (var i = 1; i <= nF; i++) {
        if (i < nF && D.phases.idx[i] === D.phases.idx[start]) continue;
        var ta = start === 0 ? cx0 : (D.t[start - 1] + D.t[start]) / 2, tb = i === nF ? cx1 : (D.t[i - 1] + D.t[i]) / 2;
        var col = phaseColor[D.phases.idx[start]], name = phaseNames[D.phases.idx[start]];
        c.globalAlpha = 0.13; c.fillStyle = col; c.fillRect(X(ta), y0, X(tb) - X(ta), y1 - y0); c.globalAlpha = 1;
        c.font = "11px " + FONT; c.textAlign = "left"; c.textBaseline = "top";
        if (X(tb) - X(ta) > c.measureText(name).width + 8) { c.fillStyle = col; c.fillText(name, X(ta) + 4, y0 + 3); }
        start = i;
      }
    }
    function axes(x0, x1, y0, y1) {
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
      c.fillText(S.label, 0, 0); c.restore();
      if (S.zero && cy0 < 0 && cy1 > 0) { c.strokeStyle = "#e03131"; c.lineWidth = 1; c.beginPath(); c.moveTo(x0, Y(0)); c.lineTo(x1, Y(0)); c.stroke(); }
    }
    function series() {
      c.strokeStyle = "#1c3f95"; c.lineWidth = 1.8; c.lineJoin = "round"; c.beginPath();
      var pen = false;
      for (var i = 0; i < nF; i++) {
        var v = S.values[i];
        if (v === null) { pen = false; continue; }
        if (pen) c.lineTo(X(D.t[i]), Y(v)); else c.moveTo(X(D.t[i]), Y(v));
        pen = true;
      }
      c.stroke();
      if (nF === 1 && S.values[0] !== null) { c.fillStyle = "#1c3f95"; c.beginPath(); c.arc(X(D.t[0]), Y(S.values[0]), 3, 0, 7); c.fill(); }
    }
    function minimum(x0, x1, y0) {  // a dashed level, a dot and its label, kept inside the plot
      var ym = Y(S.mark), xm = X(S.markTime);
      c.strokeStyle = "#c92a2a"; c.setLineDash([5, 4]); c.lineWidth = 1.2; c.beginPath(); c.moveTo(x0, ym); c.lineTo(x1, ym); c.stroke(); c.setLineDash([]);
      c.fillStyle = "#c92a2a"; c.beginPath(); c.arc(xm, ym, 4, 0, 7); c.fill();
      var lab = S.word + " " + S.mark.toFixed(S.unit === "mm" ? 1 : 3) + (S.unit === "°" ? "" : " ") + S.unit + " at " + S.markTime.toFixed(3) + " s" + (S.markPair ? " (" + S.markPair + ")" : "");
      c.font = "600 11px " + FONT; var lw = c.measureText(lab).width;
      var lx = Math.min(Math.max(xm + 8, x0 + 4), x1 - lw - 4), ly = ym - y0 > 20 ? ym - 6 : ym + 14;
      c.fillStyle = "rgba(255,255,255,0.85)"; c.fillRect(lx - 3, ly - 11, lw + 6, 14);
      c.fillStyle = "#c92a2a"; c.textAlign = "left"; c.textBaseline = "alphabetic"; c.fillText(lab, lx, ly);
    }
    function draw(frame) {
      if (!has) return;
      c.setTransform(DPR, 0, 0, DPR, 0, 0);
      c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
      var x0 = M.l, x1 = W - M.r, y0 = M.t, y1 = H - M.b;
      if (D.phases) bands(y0, y1);
      axes(x0, x1, y0, y1);
      c.save(); c.beginPath(); c.rect(x0, y0, x1 - x0, y1 - y0); c.clip();
      series();
      minimum(x0, x1, y0);
      var xc = X(D.t[frame]);  // the cursor
      c.strokeStyle = "#e03131"; c.lineWidth = 1.5; c.beginPath(); c.moveTo(xc, y0); c.lineTo(xc, y1); c.stroke();
      if (S.values[frame] !== null) { c.fillStyle = "#fff"; c.strokeStyle = "#e03131"; c.beginPath(); c.arc(xc, Y(S.values[frame]), 3.5, 0, 7); c.fill(); c.stroke(); }
      c.restore();
    }
    function timeAt(x) { return cx0 + (x - M.l) / (W - M.l - M.r) * (cx1 - cx0); }
    return { has: has, resize: resize, draw: draw, timeAt: timeAt };
  }
  FtplanChart.niceStep = niceStep;
  return FtplanChart;
})();
