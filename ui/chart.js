/* chart.js -- the dashboard's plots: hand-written SVG line charts and their exports.
 *
 * Why SVG by hand and not a library: the page needs lines, a shaded band, faint single paths, a
 * linear or log axis and a legend -- about 200 lines. uPlot (the candidate) is ~50 KB minified
 * and draws on a canvas, so "save as SVG" would still need code like this. An SVG is its own
 * export (serialised as it is shown), and a PNG is that SVG drawn on a canvas.
 *
 * FoamChart.draw(svg, spec) redraws svg from scratch; spec:
 *   { xLabel, yLabel, yLog, xInteger, empty (the text shown without data),
 *     series: [{ name, color, points: [[x, y], ...], lines: [points, ...] (several polylines
 *                drawn as one path: many faint paths cost one element), dash, width, opacity,
 *                marks (dots),
 *                legend (false: not listed), legendName,
 *                band: [[x, lo, hi], ...] }] }
 * Points with y <= 0 are dropped on a log axis. The number of points drawn is written to
 * svg.dataset.points (the browser test reads it). */
'use strict';

const FoamChart = (() => {
  const NS = 'http://www.w3.org/2000/svg';
  const W = 640, H = 360, M = { l: 58, r: 110, t: 12, b: 42 };

  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }

  /* About five round ticks over [lo, hi]. */
  function linearTicks(lo, hi, integer) {
    const span = hi - lo || 1;
    let step = Math.pow(10, Math.floor(Math.log10(span / 5)));
    for (const m of [1, 2, 5, 10]) if (span / (step * m) <= 6) { step *= m; break; }
    if (integer) step = Math.max(1, Math.round(step));
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
    return out;
  }

  function fmt(v) {
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a >= 1e4 || a < 1e-3) return v.toExponential(0).replace('e+', 'e');
    return String(+v.toPrecision(4));
  }

  /* The range of coordinate k (0: x, 1: y) over every point, line and band of series that ok
   * accepts (plain loops: 10^4+ points are redrawn per update). */
  function extent(series, k, ok) {
    let lo = Infinity, hi = -Infinity;
    const take = v => { if (ok(v)) { if (v < lo) lo = v; if (v > hi) hi = v; } };
    for (const s of series) {
      const lines = s.lines || [s.points];
      if (s.lines) for (let i = 0; i < s.points.length; i++) take(s.points[i][k]);
      for (let j = 0; j < lines.length; j++) { const l = lines[j]; for (let i = 0; i < l.length; i++) take(l[i][k]); }
      if (s.band) for (const b of s.band) { if (k === 0) take(b[0]); else { take(b[1]); take(b[2]); } }
    }
    return [lo, hi];
  }

  function draw(svg, spec) {
    const t0 = performance.now();
    svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
    svg.setAttribute('xmlns', NS);
    svg.setAttribute('role', 'img');
    svg.replaceChildren();
    const series = spec.series.filter(s => s.points.length || (s.band && s.band.length) || (s.lines && s.lines.length));
    const yok = spec.yLog ? v => v > 0 && isFinite(v) : v => isFinite(v);
    let [x0, x1] = extent(series, 0, v => isFinite(v));
    let [y0, y1] = extent(series, 1, yok);
    el('rect', { x: 0, y: 0, width: W, height: H, fill: '#fff' }, svg);
    if (!isFinite(x0)) {
      const t = el('text', { x: W / 2, y: H / 2, 'text-anchor': 'middle', fill: '#555', 'font-size': 14 }, svg);
      t.textContent = spec.empty || 'no data yet';
      svg.dataset.points = '0';
      return performance.now() - t0;
    }
    if (x0 === x1) { x0 -= 0.5; x1 += 0.5; }
    if (spec.yLog) {
      y0 = Math.pow(10, Math.floor(Math.log10(y0)));
      y1 = Math.pow(10, Math.ceil(Math.log10(y1)));
      if (y0 === y1) y1 = y0 * 10;
    } else {
      y0 = Math.min(0, y0);
      if (y0 === y1) y1 = y0 + 1;
    }
    const pw = W - M.l - M.r, ph = H - M.t - M.b;
    const sx = x => M.l + (x - x0) / (x1 - x0) * pw;
    const sy = spec.yLog
      ? y => M.t + ph - (Math.log10(y) - Math.log10(y0)) / (Math.log10(y1) - Math.log10(y0)) * ph
      : y => M.t + ph - (y - y0) / (y1 - y0) * ph;

    /* axes and grid */
    const g = el('g', { 'font-size': 11, 'font-family': 'sans-serif', fill: '#333' }, svg);
    for (const v of linearTicks(x0, x1, spec.xInteger)) {
      el('line', { x1: sx(v), x2: sx(v), y1: M.t, y2: M.t + ph, stroke: '#e3e3e3' }, g);
      el('text', { x: sx(v), y: M.t + ph + 15, 'text-anchor': 'middle' }, g).textContent = fmt(v);
    }
    const yt = [];
    if (spec.yLog) for (let v = y0; v <= y1 * 1.0001; v *= 10) yt.push(v);
    else yt.push(...linearTicks(y0, y1, false));
    for (const v of yt) {
      el('line', { x1: M.l, x2: M.l + pw, y1: sy(v), y2: sy(v), stroke: '#e3e3e3' }, g);
      el('text', { x: M.l - 6, y: sy(v) + 4, 'text-anchor': 'end' }, g).textContent = fmt(v);
    }
    el('rect', { x: M.l, y: M.t, width: pw, height: ph, fill: 'none', stroke: '#888' }, g);
    el('text', { x: M.l + pw / 2, y: H - 8, 'text-anchor': 'middle', 'font-size': 13 }, g).textContent = spec.xLabel;
    el('text', { x: 14, y: M.t + ph / 2, 'text-anchor': 'middle', 'font-size': 13,
                 transform: `rotate(-90 14 ${M.t + ph / 2})` }, g).textContent = spec.yLabel;

    /* bands, then lines; a path per series, one string each (fast for 10^4+ points) */
    const clip = 'c' + Math.random().toString(36).slice(2, 8);
    el('rect', { x: M.l, y: M.t, width: pw, height: ph }, el('clipPath', { id: clip }, el('defs', {}, svg)));
    const plot = el('g', { 'clip-path': `url(#${clip})` }, svg);
    let drawn = 0;
    for (const s of series) {
      if (!s.band || !s.band.length) continue;
      const b = s.band.filter(p => yok(p[1]) && yok(p[2]));
      if (!b.length) continue;
      let d = 'M' + b.map(p => sx(p[0]).toFixed(1) + ',' + sy(p[2]).toFixed(1)).join('L');
      d += 'L' + b.reverse().map(p => sx(p[0]).toFixed(1) + ',' + sy(p[1]).toFixed(1)).join('L') + 'Z';
      el('path', { d, fill: s.color, 'fill-opacity': 0.2, stroke: 'none' }, plot);
    }
    /* coordinates to 0.1 px by integer rounding (toFixed is twice as slow on 10^4+ points);
     * every line of a series in one path string, points that cannot be drawn skipped */
    const r1 = v => ((v * 10 + 0.5) | 0) / 10;
    for (const s of series) {
      const lines = s.lines || [s.points];
      let d = '', pts = null;
      for (let j = 0; j < lines.length; j++) {
        const l = lines[j];
        let first = true;
        for (let i = 0; i < l.length; i++) {
          const p = l[i];
          if (!yok(p[1]) || !isFinite(p[0])) continue;
          d += (first ? 'M' : 'L') + r1(sx(p[0])) + ',' + r1(sy(p[1]));
          first = false;
          drawn++;
        }
        if (!first && !pts) pts = l.filter(p => yok(p[1]) && isFinite(p[0]));
      }
      if (!pts) continue;
      const a = { d, fill: 'none', stroke: s.color, 'stroke-width': s.width || 2,
                  'stroke-linejoin': 'round', 'stroke-opacity': s.opacity || 1 };
      if (s.dash) a['stroke-dasharray'] = s.dash;
      el('path', a, plot);
      if (pts.length === 1 || s.marks)
        for (const p of pts) el('circle', { cx: sx(p[0]), cy: sy(p[1]), r: 2.5, fill: s.color }, plot);
    }

    /* legend */
    let ly = M.t + 10;
    for (const s of series) {
      if (s.legend === false) continue;
      const lg = el('g', { 'font-size': 12, 'font-family': 'sans-serif' }, svg);
      const la = { x1: W - M.r + 8, x2: W - M.r + 30, y1: ly, y2: ly, stroke: s.color, 'stroke-width': 3 };
      if (s.dash) la['stroke-dasharray'] = s.dash;
      el('line', la, lg);
      el('text', { x: W - M.r + 35, y: ly + 4, fill: '#222' }, lg).textContent = s.legendName || s.name;
      ly += 17;
    }
    svg.dataset.points = String(drawn);
    return performance.now() - t0;
  }

  function source(svg) {
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + new XMLSerializer().serializeToString(svg);
  }

  function download(name, blob) {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  }

  /* The SVG drawn on a canvas at 2x, as a PNG blob. */
  function png(svg) {
    return new Promise((resolve, reject) => {
      const img = new Image();
      const url = URL.createObjectURL(new Blob([source(svg)], { type: 'image/svg+xml' }));
      img.onload = () => {
        const c = document.createElement('canvas');
        c.width = W * 2; c.height = H * 2;
        const ctx = c.getContext('2d');
        ctx.drawImage(img, 0, 0, c.width, c.height);
        URL.revokeObjectURL(url);
        c.toBlob(b => b ? resolve(b) : reject(new Error('PNG encoding failed')), 'image/png');
      };
      img.onerror = () => { URL.revokeObjectURL(url); reject(new Error('could not render the SVG')); };
      img.src = url;
    });
  }

  function csv(header, rows) {
    const cell = v => (v === undefined || v === null) ? '' : String(v);
    return [header.join(','), ...rows.map(r => r.map(cell).join(','))].join('\n') + '\n';
  }

  return { draw, source, download, png, csv };
})();
