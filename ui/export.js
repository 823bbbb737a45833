/* export.js -- every plot's data as CSV and the plot itself as SVG or PNG, and the network
 * snapshot as SVG: the buttons under each plot. */
'use strict';

const FoamExport = (() => {
  const { $, say } = FoamDom;
  const { state } = FoamState;

  function ensembleCsv(which) {
    const r = state.ensemble.result;
    if (!r) return '';
    if (which !== 'distribution') return FoamEnsemblePlots.csv(r);
    const pts = FoamPlots.chosenPoints(FoamEnsemblePlots.points(r));
    const ns = [...new Set(pts.flatMap(p => Object.keys(p.fractions).map(Number)))].sort((a, b) => a - b);
    return FoamChart.csv(['n', ...pts.flatMap(p => ['t=' + p.t, 't=' + p.t + '_se'])],
                        ns.map(n => [n, ...pts.flatMap(p => [p.fractions[n], p.se[n]])]));
  }

  function csvOf(which) {
    if (state.view === 'ensemble') return ensembleCsv(which);
    const sp = FoamPlots.sessionSpecs(), NS = FoamPlots.NS;
    /* the kinetic point at a chain point's time (the same recording time, to rounding) */
    const kat = t => sp.kpts.find(k => Math.abs(k.t - t) <= 1e-9 * Math.max(1, t));
    const kin = sp.kpts.length > 0;
    if (which === 'fractions')
      return FoamChart.csv(['t', 'ruptures', 'cells', ...NS.map(n => 'f' + n), ...(kin ? NS.map(n => 'kinetic_f' + n) : [])],
        sp.pts.map(p => { const k = kat(p.t); return [p.t, p.ruptures, p.cells, ...NS.map(n => p.fractions[n] || 0),
                         ...(kin ? NS.map(n => k ? (k.fractions[n] || 0) : '') : [])]; }));
    if (which === 'gel')
      return FoamChart.csv(['t', 'ruptures', 'gel_fraction', ...(kin ? ['kinetic_gel_fraction'] : [])],
        sp.pts.map(p => { const k = kat(p.t); return [p.t, p.ruptures, p.gel, ...(kin ? [k ? k.gel : ''] : [])]; }));
    const ns = [...new Set(sp.chosen.flatMap(p => Object.keys(p.fractions).map(Number)))].sort((a, b) => a - b);
    return FoamChart.csv(['n', ...sp.chosen.map(p => 't=' + p.t)], ns.map(n => [n, ...sp.chosen.map(p => p.fractions[n] || 0)]));
  }

  function init() {
    for (const which of ['fractions', 'distribution', 'gel']) {
      const svg = $('plot-' + which);
      const name = () => `${state.view === 'ensemble' ? state.ensemble.id : state.selected}-${which}`;
      $(`${which}-csv`).addEventListener('click', () =>
        FoamChart.download(name() + '.csv', new Blob([csvOf(which)], { type: 'text/csv' })));
      $(`${which}-svg`).addEventListener('click', () =>
        FoamChart.download(name() + '.svg', new Blob([FoamChart.source(svg)], { type: 'image/svg+xml' })));
      $(`${which}-png`).addEventListener('click', async () => {
        try { FoamChart.download(name() + '.png', await FoamChart.png(svg)); }
        catch (e) { say('plot-note', e.message); }
      });
    }
    $('snap-dl').addEventListener('click', () =>
      FoamChart.download(`${state.selected}-snapshot.svg`, new Blob([state.snapSvg], { type: 'image/svg+xml' })));
  }

  return { init };
})();
