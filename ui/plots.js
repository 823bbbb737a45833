/* plots.js -- what the three plots show: for a session, its record's curves (fractions of
 * n = 3..8 and gel fraction against time, the distribution over n at chosen times) with the
 * kinetic overlay dashed; for an ensemble, its result (FoamEnsemblePlots). Drawing is FoamChart's.
 * later() coalesces the redraws asked for by a burst of stream events into one per frame. */
'use strict';

const FoamPlots = (() => {
  const { $, say, fmtNum } = FoamDom;
  const { state, record } = FoamState;
  const NS = [3, 4, 5, 6, 7, 8];
  /* the snapshot's palette (core/network/svg.c), darkened where a line on white would be faint */
  const COLORS = { 3: '#d73027', 4: '#f46d43', 5: '#b8860b', 6: '#1a9850', 7: '#4575b4', 8: '#313695' };
  const RAMP = ['#4575b4', '#1a9850', '#b8860b', '#f46d43', '#d73027', '#762a83'];
  const KINETIC_DASH = '6 4';
  let pending = 0;

  /* The points nearest to the times typed in (or four spread over the record). */
  function chosenPoints(pts) {
    if (!pts.length) return [];
    const typed = $('dist-times').value.split(/[\s,;]+/).filter(Boolean).map(Number).filter(isFinite);
    const want = typed.length ? typed
      : [...new Set([0, 1, 2, 3].map(i => Math.round(i * (pts.length - 1) / 3)))].map(i => pts[i].t);
    const out = [];
    for (const t of want) {
      let best = pts[0];
      for (const p of pts) if (Math.abs(p.t - t) < Math.abs(best.t - t)) best = p;
      if (!out.includes(best)) out.push(best);
    }
    return out;
  }

  /* The distribution over n at the chosen points, with a band where they carry an SE. */
  function distributionSpec(chosen, yLabel) {
    return {
      xLabel: 'sides n', yLabel, yLog: $('dist-log').checked, xInteger: true,
      series: chosen.map((p, i) => {
        const ns = Object.keys(p.fractions || {}).map(Number).sort((a, b) => a - b).filter(n => n <= 40);
        const s = { name: `t = ${fmtNum(p.t)}`, color: RAMP[i % RAMP.length], marks: true,
                    points: ns.map(n => [n, p.fractions[n]]) };
        if (p.se) s.band = ns.filter(n => typeof p.se[n] === 'number').map(n => [n, p.fractions[n] - p.se[n], p.fractions[n] + p.se[n]]);
        return s;
      }),
    };
  }

  function sessionSpecs() {
    const rec = record(state.selected);
    const krec = rec.overlay ? record(rec.overlay) : null;
    const pts = rec.points, kpts = krec ? krec.points : [];
    const frac = (p, n) => (p.fractions && p.fractions[n]) || 0;
    const fractions = {
      xLabel: 't (ruptures / initial cells)', yLabel: 'fraction of cells',
      series: NS.map(n => ({ name: `${n}-gons`, color: COLORS[n], points: pts.map(p => [p.t, frac(p, n)]) }))
        .concat(kpts.length ? NS.map(n => ({ name: `kinetic ${n}`, color: COLORS[n], dash: KINETIC_DASH,
          width: 1.5, legend: n === 3, legendName: 'kinetic', points: kpts.map(p => [p.t, frac(p, n)]) })) : []),
    };
    const gel = {
      xLabel: 't (ruptures / initial cells)', yLabel: 'gel fraction (largest cell\'s share of sides)',
      series: [{ name: 'chain', color: '#222', points: pts.map(p => [p.t, p.gel]) }]
        .concat(kpts.length ? [{ name: 'kinetic', color: '#d73027', dash: KINETIC_DASH, points: kpts.map(p => [p.t, p.gel]) }] : []),
    };
    const chosen = chosenPoints(pts);
    return { fractions, gel, distribution: distributionSpec(chosen, 'fraction of cells'), pts, kpts, chosen };
  }

  function redrawSession() {
    if (!state.selected) return;
    const sp = sessionSpecs();
    const ms = FoamChart.draw($('plot-fractions'), sp.fractions) + FoamChart.draw($('plot-gel'), sp.gel) +
               FoamChart.draw($('plot-distribution'), sp.distribution);
    say('plot-note', (record(state.selected).series
      ? `${sp.pts.length} points of the session's series (recorded by the server)`
      : `${sp.pts.length} points recorded by this page (stepped in pieces: no series on the server)`) +
      `; plots drawn in ${ms.toFixed(1)} ms`);
  }

  function redrawEnsemble() {
    const r = state.ensemble.result;
    if (!r) {
      const empty = { xLabel: 't', yLabel: '', series: [], empty: 'waiting for the ensemble to finish' };
      for (const w of ['fractions', 'gel', 'distribution']) FoamChart.draw($('plot-' + w), empty);
      return;
    }
    const paths = $('show-paths').checked;
    const chosen = chosenPoints(FoamEnsemblePlots.points(r));
    const ms = FoamChart.draw($('plot-fractions'), FoamEnsemblePlots.fractionsSpec(r, NS, COLORS, paths)) +
      FoamChart.draw($('plot-gel'), FoamEnsemblePlots.gelSpec(r, paths)) +
      FoamChart.draw($('plot-distribution'), distributionSpec(chosen, `mean fraction of cells (${r.replicas} replicas, +-1 SE)`));
    say('plot-note', `mean of ${r.replicas} replicas at ${(r.mean.t || r.times).length} times, ` +
        `band +-1 standard error; plots drawn in ${ms.toFixed(1)} ms`);
  }

  function redraw() {
    cancelAnimationFrame(pending);
    pending = 0;
    if (state.view === 'ensemble') redrawEnsemble();
    else redrawSession();
  }

  function later() { if (!pending) pending = requestAnimationFrame(redraw); }

  function init() {
    for (const id of ['dist-log', 'show-paths', 'dist-times']) $(id).addEventListener('change', redraw);
  }

  return { init, redraw, later, sessionSpecs, chosenPoints, NS };
})();
