/* step.js -- the session shown: its title and state, followed live (FoamFollow: the event
 * stream, polling only while the stream is down), and stepping it to a time or by ruptures,
 * with progress and cancel.
 *
 * A session with a series on the server is stepped in one request: the stream's "point"
 * events grow its curves and "progress" events move the bar, and the series is read once when
 * the stream opens and once when the step ends (a check that nothing was missed). A session
 * without a series (the fallback) is stepped in P requests ("points on the curves"), the
 * histogram and gel fraction read after each piece; each piece's end is its stream's "end". */
'use strict';

const FoamStep = (() => {
  const { $, say, fmtNum, clearErrors, showError } = FoamDom;
  const { state, record, readSeries, addSeriesEvent, readPoint, addPoint } = FoamState;
  let shown = null; /* { id, follow, loading, again } for the session shown */

  /* ---- what the session holds: read on open and whenever its stream asks ---- */

  async function load(id) {
    const rec = record(id);
    /* a session this page did not create: it has a series if GET .../series answers */
    if (rec.series === undefined && state.caps.ensembles)
      rec.series = await readSeries(id).then(() => true, e => { if (e.status === 404) return false; throw e; });
    else if (rec.series) await readSeries(id);
    else if (!rec.points.length) addPoint(rec, await readPoint(id));
    $('points-box').hidden = !!rec.series;
  }

  /* load(), one at a time: a request to sync while one runs is done once after it */
  async function sync(v) {
    if (v.loading) { v.again = true; return; }
    v.loading = true;
    try {
      do {
        v.again = false;
        await load(v.id);
        if (shown === v) FoamPlots.redraw();
      } while (v.again && shown === v);
    } catch (e) {
      if (shown === v) showError($('session'), e, 'step-err');
    } finally {
      v.loading = false;
    }
  }

  function listener(v) {
    return {
      sync: () => { if (!state.jobs.has(v.id) || record(v.id).series) sync(v); },
      point: ev => {
        const rec = record(v.id);
        if (!rec.series) return;
        if (addSeriesEvent(rec, ev)) FoamPlots.later();
        else sync(v); /* points missed before this one */
      },
      progress: p => progress(v.id, p),
      end: p => { progress(v.id, p); FoamSessions.refresh().catch(() => {}); },
      closed: () => { if (shown === v) close(); },
    };
  }

  /* ---- the session shown ---- */

  function open(id) {
    if (shown && shown.id !== id) FoamOverlay.drop(shown.id);
    FoamEnsemblePanel.leave();
    state.selected = id;
    state.view = 'session';
    $('step').hidden = false;
    $('ens-cancel-btn').hidden = true;
    $('paths-label').hidden = true;
    $('overlay-btn').hidden = false;
    for (const tr of $('sessions').tBodies[0].rows) tr.className = tr.dataset.id === id ? 'sel' : '';
    for (const tr of $('ensembles').tBodies[0].rows) tr.className = '';
    const s = state.sessions.find(x => x.id === id);
    $('session').hidden = false;
    clearErrors($('session'));
    $('snap-img').hidden = true;
    $('snap-img').removeAttribute('src');
    if (s) show(s);
    FoamPlots.redraw();
    if (!shown || shown.id !== id) {
      if (shown) shown.follow.stop();
      shown = { id, loading: false, again: false };
      shown.follow = FoamFollow.follow(id, listener(shown));
    } else {
      sync(shown);
    }
    if (s && s.options && s.options.geometry) FoamSnapshot.refresh();
  }

  /* Nothing shown (the session was deleted, or an ensemble is shown instead). */
  function close() {
    if (shown) { FoamOverlay.drop(shown.id); shown.follow.stop(); shown = null; }
    if (state.view === 'session') { state.selected = ''; $('session').hidden = true; }
  }

  function stateText(s) {
    return `t = ${fmtNum(s.time)}, ${s.ruptures} ruptures, ${fmtNum(s.cells)} cells, ` +
           `gel fraction ${fmtNum(s.gel_fraction)}`;
  }

  function show(s) {
    say('s-title', `${s.id}: ${s.model} ${s.preset}, ${s.initial_cells} cells, seed ${s.seed}`);
    if (!(s.busy && FoamFollow.streaming(s.id))) /* a stream's progress is newer than the list */
      say('s-state', `${stateText(s)}; ${FoamSessions.progressText(s)}` + (s.busy ? pollNote(s.id) : ''));
    const net = s.model === 'network';
    $('snap-box').hidden = !net;
    $('snap-note').hidden = !net || (s.options && s.options.geometry);
    $('snap-btn').disabled = !(s.options && s.options.geometry);
    $('overlay-btn').disabled = s.model === 'kinetic' || state.jobs.has(s.id);
    FoamOverlay.button(s.id);
    $('cancel-btn').disabled = !(state.jobs.has(s.id) || s.busy);
    $('run-btn').disabled = state.jobs.has(s.id);
  }

  /* A step's progress p (an event, or a poll) shown for the session shown. */
  function progress(id, p) {
    if (id !== state.selected || state.view !== 'session') return;
    const job = state.jobs.get(id);
    let f = p.target ? p.done / p.target : 0;
    if (job) {
      const piece = job.until !== undefined ? (p.time - job.from) / (job.until - job.from) : f;
      f = (job.piece - 1 + Math.min(1, Math.max(0, piece || 0))) / job.pieces;
    }
    if (p.state === 'running') $('progress').value = Math.min(1, Math.max(0, f || 0));
    $('cancel-btn').disabled = p.state !== 'running' && !job;
    say('s-state', `${stateText(p)}; ` + (p.state === 'running'
      ? `running, ${p.done} ruptures done` + (job && job.pieces > 1 ? ` (piece ${job.piece}/${job.pieces})` : '')
      : p.state + (p.stop ? ` (${p.stop})` : '')) + pollNote(id));
  }

  /* What the state line says of a step followed by polling rather than its event stream. */
  function pollNote(id) {
    return FoamFollow.streaming(id) ? '' : ' (polled: no event stream)';
  }

  /* ---- stepping ---- */

  /* One step request; resolves when the step has ended. */
  async function stepOnce(id, body) {
    await FoamFollow.ready(id);
    const before = FoamFollow.ends(id);
    const s = await FoamApi.request('POST', `/v1/sessions/${id}/step`, Object.assign({ wait: false }, body));
    if (s.busy) await FoamFollow.ended(id, before);
    return s;
  }

  /* The fallback: `target` (a time, or ruptures to add) in job.pieces requests, a point read
   * after each. */
  async function stepInPieces(id, job, mode, target) {
    const rec = record(id);
    const s0 = await FoamApi.request('GET', `/v1/sessions/${id}`);
    addPoint(rec, await readPoint(id));
    let done = 0;
    for (let i = 1; i <= job.pieces && !job.cancelled; i++) {
      const body = {};
      if (mode === 'time') body.until_time = s0.time + (target - s0.time) * i / job.pieces;
      else { const upto = Math.round(target * i / job.pieces); body.ruptures = upto - done; done = upto; }
      if (body.ruptures === 0) continue;
      job.piece = i;
      job.from = rec.points[rec.points.length - 1].t;
      job.until = body.until_time;
      await stepOnce(id, body);
      addPoint(rec, await readPoint(id));
      $('progress').value = i / job.pieces;
      if (id === state.selected) FoamPlots.redraw();
      const s = await FoamApi.request('GET', `/v1/sessions/${id}`);
      if (s.absorbed || (s.operation && s.operation.stop === 'cancelled')) break;
    }
  }

  async function run(ev) {
    ev.preventDefault();
    const form = $('step');
    clearErrors(form);
    const id = state.selected;
    const mode = form.querySelector('[name="mode"]:checked').value;
    const target = Number($('target').value);
    /* the form names its target after the API's field, so a 422 lands next to it */
    $('target').name = mode === 'time' ? 'until_time' : 'ruptures';
    const rec = record(id);
    const job = { cancelled: false, piece: 1, pieces: rec.series ? 1 : Math.max(1, Math.min(1000, Math.round(Number($('points').value) || 1))) };
    FoamOverlay.drop(id); /* the overlay covered the curves as they were */
    state.jobs.set(id, job);
    const follow = FoamFollow.follow(id, {}); /* the stream stays while the step runs, shown or not */
    $('run-btn').disabled = true;
    $('cancel-btn').disabled = false;
    $('progress').value = 0;
    try {
      if (rec.series) {
        const s0 = await FoamApi.request('GET', `/v1/sessions/${id}`);
        job.from = s0.time;
        if (mode === 'time') job.until = target;
        await stepOnce(id, mode === 'time' ? { until_time: target } : { ruptures: target });
        await readSeries(id);
      } else {
        await stepInPieces(id, job, mode, target);
      }
      $('progress').value = 1;
    } catch (e) {
      showError(form, e, 'step-err');
    } finally {
      state.jobs.delete(id);
      follow.stop();
      if (id === state.selected) {
        $('run-btn').disabled = false;
        $('cancel-btn').disabled = true;
        FoamPlots.redraw();
      }
      FoamSessions.refresh().catch(() => {});
    }
  }

  async function cancel() {
    const id = state.selected;
    const job = state.jobs.get(id);
    if (job) job.cancelled = true;
    try {
      await FoamApi.request('POST', `/v1/sessions/${id}/cancel`);
    } catch (e) {
      if (e.status !== 409) showError($('step'), e, 'step-err');
    }
  }

  function init() {
    $('step').addEventListener('submit', run);
    $('cancel-btn').addEventListener('click', cancel);
    for (const r of document.querySelectorAll('[name="mode"]'))
      r.addEventListener('change', () => {
        const time = $('mode-time').checked;
        $('target-label').textContent = time ? 'until time t' : 'ruptures to add';
        $('target').value = time ? '0.9' : '5000';
        $('target').step = time ? 'any' : '1';
      });
    FoamDom.clearOnInput($('step'));
  }

  return { init, open, close, show };
})();
