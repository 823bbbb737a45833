/* ensemble-plots.js -- an ensemble's result as the dashboard's plots: the mean of every curve with a
 * band of +-1 standard error and, on request, each replica's path drawn faint.
 *
 * The result is the JSON of an ensemble (codec/jsonensemble.c, branch "ensemble"):
 *   { times: [...], replicas, mean: { t: [...], gel_fraction: [...], p3: [...], ... },
 *     se: { same keys }, paths: [{ replica, seed, t: [...], p3: [...], ... }] }
 * where p_n is the fraction of cells with n sides; null marks a value that does not exist
 * (one replica's SE, a time a replica never reached). */
'use strict';

const FoamEnsemblePlots = (() => {
  const num = v => (typeof v === 'number' && isFinite(v)) ? v : NaN;

  /* One quantity (key) as mean points, SE band and faint paths. */
  function curve(result, key, style, withPaths) {
    const t = result.mean.t || result.times, m = result.mean[key] || [], se = (result.se || {})[key] || [];
    const points = [], band = [];
    for (let i = 0; i < t.length; i++) {
      const y = num(m[i]);
      if (!isFinite(y)) continue;
      points.push([num(t[i]), y]);
      if (isFinite(num(se[i]))) band.push([num(t[i]), y - se[i], y + se[i]]);
    }
    const out = [];
    if (withPaths && result.paths)
      out.push({ name: `${style.name}, single replicas`, color: style.color, width: 0.8, opacity: 0.18,
                 legend: false, points: [], lines: result.paths.map(p => {
                   const pt = p.t || result.times, pv = p[key] || [], pts = [];
                   for (let i = 0; i < pt.length; i++) if (isFinite(num(pv[i]))) pts.push([num(pt[i]), pv[i]]);
                   return pts;
                 }) });
    out.push({ name: style.name, color: style.color, width: 2.2, points, band });
    return out;
  }

  function fractionsSpec(result, ns, colors, withPaths) {
    return {
      xLabel: 't (ruptures / initial cells)', yLabel: `fraction of cells (mean of ${result.replicas}, +-1 SE)`,
      series: ns.flatMap(n => curve(result, 'p' + n, { name: `${n}-gons`, color: colors[n] }, withPaths)),
    };
  }

  function gelSpec(result, withPaths) {
    return {
      xLabel: 't (ruptures / initial cells)', yLabel: `gel fraction (mean of ${result.replicas}, +-1 SE)`,
      series: curve(result, 'gel_fraction', { name: 'gel fraction', color: '#222' }, withPaths),
    };
  }

  /* The mean (and SE) of every p_n at each time, as the points the distribution plot takes:
   * [{ t, fractions: {n: mean}, se: {n: se} }]. */
  function points(result) {
    const t = result.mean.t || result.times, se = result.se || {};
    const keys = Object.keys(result.mean).filter(k => /^p\d+$/.test(k));
    return t.map((ti, i) => {
      const fractions = {}, err = {};
      for (const k of keys) {
        const m = num(result.mean[k][i]), e = num((se[k] || [])[i]);
        if (isFinite(m)) fractions[k.slice(1)] = m;
        if (isFinite(m) && isFinite(e)) err[k.slice(1)] = e;
      }
      return { t: num(ti), fractions, se: err };
    });
  }

  /* The mean and SE of every quantity by time, as CSV. */
  function csv(result) {
    const head = ['t'], cols = [result.mean.t || result.times];
    for (const k of Object.keys(result.mean)) {
      if (k === 't') continue;
      head.push(k, k + '_se');
      cols.push(result.mean[k], (result.se || {})[k] || []);
    }
    return FoamChart.csv(head, cols[0].map((_, i) => cols.map(c => c[i])));
  }

  return { fractionsSpec, gelSpec, points, csv };
})();
