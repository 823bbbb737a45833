/* overlay.js -- the kinetic solution from a chain's start, drawn dashed over the chain's curves.
 *
 * The overlay is a kinetic session this page creates (same preset, cells and histogram; the
 * chain's recording times when it has a series) and steps to the chain's last time, its curves
 * growing from its event stream. It exists for the comparison only, so the page deletes it as
 * soon as it is not needed: the button pressed again, another session or an ensemble shown,
 * the chain stepped again or deleted, and (best effort, a keepalive request) the page left. */
'use strict';

const FoamOverlay = (() => {
  const { $, showError, clearErrors } = FoamDom;
  const { state, record, readSeries, readPoint, addPoint, addSeriesEvent } = FoamState;
  const jobs = new Map(); /* chain id -> { cancelled, kinetic } while one is computed */

  function button(chainId) {
    const b = $('overlay-btn');
    if (chainId !== state.selected) return;
    const on = !!record(chainId).overlay || jobs.has(chainId);
    b.setAttribute('aria-pressed', String(on));
    b.dataset.state = jobs.has(chainId) ? 'computing' : on ? 'on' : 'off';
  }

  async function del(id) {
    try { await FoamApi.request('DELETE', `/v1/sessions/${id}`); }
    catch (e) { if (e.status !== 404) throw e; }
  }

  /* Delete chainId's overlay (or stop computing it). */
  async function drop(chainId) {
    const rec = state.records.get(chainId);
    const job = jobs.get(chainId);
    if (job) { job.cancelled = true; jobs.delete(chainId); }
    const k = (rec && rec.overlay) || (job && job.kinetic);
    if (rec) rec.overlay = '';
    button(chainId);
    if (!k) return;
    state.records.delete(k);
    if (chainId === state.selected) FoamPlots.redraw();
    await del(k).catch(e => showError($('session'), e, 'overlay-err'));
  }

  /* Step the kinetic session k to the chain's times: one request when it records a series
   * (the stream brings its points), else one per chain point. */
  async function compute(job, rec, k, chainId) {
    const krec = record(k);
    krec.series = !!rec.series;
    const redraw = () => { if (chainId === state.selected && !job.cancelled) FoamPlots.later(); };
    const follow = FoamFollow.follow(k, {
      point: ev => { if (krec.series && !addSeriesEvent(krec, ev)) readSeries(k).then(redraw, () => {}); else redraw(); },
    });
    const stepTo = async t => {
      await FoamFollow.ready(k);
      const before = FoamFollow.ends(k);
      const st = await FoamApi.request('POST', `/v1/sessions/${k}/step`, { until_time: t, wait: false });
      if (st.busy) await FoamFollow.ended(k, before);
    };
    try {
      if (rec.series) {
        await readSeries(k);
        await stepTo(rec.points[rec.points.length - 1].t);
        if (!job.cancelled) await readSeries(k);
      } else {
        addPoint(krec, await readPoint(k));
        for (const p of rec.points) {
          if (job.cancelled) break;
          if (p.t <= 0) continue;
          await stepTo(p.t);
          if (!job.cancelled) addPoint(krec, await readPoint(k));
          redraw();
        }
      }
    } finally {
      follow.stop();
    }
  }

  async function start(chainId) {
    const s = state.sessions.find(x => x.id === chainId);
    const rec = record(chainId);
    if (!s || !rec.points.length) return;
    const job = { cancelled: false, kinetic: '' };
    jobs.set(chainId, job);
    button(chainId);
    try {
      const body = { model: 'kinetic', preset: s.preset, cells: s.initial_cells };
      if (s.options && s.options.histogram) body.histogram = s.options.histogram;
      if (rec.series) body.record = { times: rec.times, K: rec.K };
      const k = await FoamApi.request('POST', '/v1/sessions', body);
      job.kinetic = k.id;
      if (job.cancelled) return del(k.id); /* dropped while it was being created */
      rec.overlay = k.id;
      await compute(job, rec, k.id, chainId);
      if (jobs.get(chainId) === job) jobs.delete(chainId);
      button(chainId);
      if (!job.cancelled && chainId === state.selected) FoamPlots.redraw();
      FoamSessions.refresh().catch(() => {});
    } catch (e) {
      if (job.cancelled) return;
      showError($('session'), e, 'overlay-err');
      await drop(chainId);
    }
  }

  function toggle() {
    const id = state.selected;
    clearErrors($('overlay-err').parentElement);
    if (record(id).overlay || jobs.has(id)) drop(id);
    else start(id);
  }

  /* Leaving the page: ask the server to delete every overlay (the page cannot wait). */
  function leave() {
    for (const [, rec] of state.records) {
      if (!rec.overlay) continue;
      fetch(`${FoamApi.base()}/v1/sessions/${rec.overlay}`,
            { method: 'DELETE', headers: FoamApi.authHeaders(), keepalive: true }).catch(() => {});
    }
  }

  function init() {
    $('overlay-btn').addEventListener('click', toggle);
    window.addEventListener('pagehide', leave);
  }

  return { init, drop, button };
})();
