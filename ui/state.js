/* state.js -- what the dashboard knows: the server's models and capabilities, the session list,
 * what is selected, and each session's record of curves.
 *
 * A record holds a session's points over time, [{t, ruptures, cells, fractions: {n: f}, gel}].
 * For a session with a series on the server (sessions the page creates ask for "record") the
 * record is that series: read once when the session is opened or its event stream (re)opens,
 * then grown by the stream's "point" events. For a session without one it is the page's own
 * (the fallback: a step cut into pieces, the histogram and gel fraction read after each; kept
 * per tab, lost on reload). */
'use strict';

const FoamState = (() => {
  const state = {
    models: [],
    sessions: [],
    selected: '',       /* the session shown, or '' */
    view: 'session',    /* what the plots show: the selected session or ensemble */
    records: new Map(), /* id -> { points, series (true/false/undefined: not known yet), times, K, overlay } */
    jobs: new Map(),    /* id -> the step this page runs on it { cancelled, mode, from, target, piece, pieces } */
    ensembles: null,    /* null until the panel is opened; [] when the server has none */
    ensemble: null,     /* the selected ensemble { id, result } */
    caps: { ensembles: false }, /* the server has /v1/ensembles, and with them session series */
    snapSvg: '',
  };

  function record(id) {
    if (!state.records.has(id)) state.records.set(id, { points: [], overlay: '' });
    return state.records.get(id);
  }

  /* One series point (a column row of GET .../series, or a "point" event) as a record point. */
  function seriesPoint(get, K) {
    const fractions = {};
    for (let n = 3; n <= K; n++) { const v = get('p' + n); if (v !== null && v !== undefined) fractions[n] = v; }
    return { t: get('t'), cells: get('cells'), gel: get('gel_fraction'), fractions };
  }

  /* The session's series as its record's points (replacing them, unless the record already
   * has more: events that arrived while this was read). */
  async function readSeries(id) {
    const sr = await FoamApi.request('GET', `/v1/sessions/${id}/series`);
    const rec = record(id);
    const pts = sr.t.map((_, i) => seriesPoint(k => sr[k] ? sr[k][i] : undefined, sr.K));
    if (pts.length >= rec.points.length) rec.points = pts;
    rec.times = sr.times;
    rec.K = sr.K;
    return rec;
  }

  /* A "point" event (index, time, and the series columns): appended when it is the next
   * point; false when points are missing before it (the caller reads the series again). */
  function addSeriesEvent(rec, ev) {
    if (ev.index < rec.points.length) return true;
    if (ev.index > rec.points.length || !rec.K) return false;
    rec.points.push(seriesPoint(k => k === 't' ? (ev.t !== undefined ? ev.t : ev.time) : ev[k], rec.K));
    return true;
  }

  /* The histogram and gel fraction now, as a point (the fallback's curves). */
  async function readPoint(id) {
    const [h, g] = await Promise.all([FoamApi.request('GET', `/v1/sessions/${id}/histogram`),
                                      FoamApi.request('GET', `/v1/sessions/${id}/gel`)]);
    return { t: h.time, ruptures: h.ruptures, cells: h.cells, fractions: h.fractions,
             gel: g.gel_fraction };
  }

  function addPoint(rec, p) {
    const last = rec.points[rec.points.length - 1];
    if (last && last.ruptures === p.ruptures && last.t === p.t) return;
    rec.points.push(p);
  }

  return { state, record, readSeries, addSeriesEvent, readPoint, addPoint };
})();
