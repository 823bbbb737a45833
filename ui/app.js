/* app.js -- the dashboard page: connect, list and create sessions, step them while recording
 * curves, and plot what was recorded (fractions, distributions, gel fraction, a kinetic overlay,
 * the network snapshot). It uses the public API only, through FoamApi; plots are FoamPlot's.
 *
 * Curves over time come from the session's series when the server records one (sessions the
 * page creates ask for "record": every dt up to T, sides 3..K; GET .../series is polled while
 * a step runs). A server without series (no /v1/ensembles either: the page asks once, at
 * connect), or a session created without "record", gets the fallback: a step is cut into P
 * requests ("points"), the histogram and gel fraction read after each; those curves are the
 * page's own record (kept per tab, lost on reload).
 *
 * Ensembles (POST /v1/ensembles, on servers that have them) are reduced by the server: the page
 * polls the ensemble's state and, once done, plots its result (FoamEnsemble). */
'use strict';

(() => {
  const $ = id => document.getElementById(id);
  const NS = [3, 4, 5, 6, 7, 8];
  /* the snapshot's palette (core/network/svg.c), darkened where a line on white would be faint */
  const COLORS = { 3: '#d73027', 4: '#f46d43', 5: '#b8860b', 6: '#1a9850', 7: '#4575b4', 8: '#313695' };
  const KINETIC_DASH = '6 4';

  const state = {
    models: [],
    sessions: [],
    selected: '',
    records: new Map(), /* id -> { points: [{t, ruptures, cells, fractions, gel}], overlay: id } */
    jobs: new Map(),    /* id -> { cancelled } while the page is stepping it */
    overlays: new Set(), /* ids whose kinetic overlay is being computed */
    listSeq: 0,         /* the latest session list request (older answers are dropped) */
    timer: 0,
    view: 'session',   /* what the plots show: the selected session or ensemble */
    ensembles: null,   /* null until the panel is opened; [] when the server has none */
    ensemble: null,    /* the selected ensemble { id, result } */
    caps: { ensembles: false }, /* the server has /v1/ensembles, and with them session series */
  };

  /* ---- messages next to the control that caused them ---- */

  function clearErrors(scope) {
    for (const e of scope.querySelectorAll('.err')) { e.textContent = ''; e.hidden = true; }
    for (const e of scope.querySelectorAll('[aria-invalid]')) e.removeAttribute('aria-invalid');
  }

  /* Show err next to the control named by its field (or fallbackId's message slot). */
  function showError(scope, err, fallbackId) {
    let slot = null, control = null;
    if (err.field) {
      control = scope.querySelector(`[name="${err.field}"]`);
      slot = scope.querySelector(`.err[data-for="${err.field}"]`);
    }
    if (!slot) slot = $(fallbackId);
    slot.textContent = err.status ? `${err.detail} (${err.status}${err.title ? ' ' + err.title : ''})` : err.detail;
    slot.hidden = false;
    if (control) { control.setAttribute('aria-invalid', 'true'); control.focus(); }
  }

  function say(id, text) { $(id).textContent = text; }

  /* ---- connect ---- */

  async function connect() {
    const form = $('connect');
    clearErrors(form);
    FoamApi.setServer($('server').value);
    FoamApi.setToken($('token').value);
    say('conn-state', 'connecting...');
    try {
      const m = await FoamApi.request('GET', '/v1/models');
      state.models = m.models;
      state.caps.ensembles = await FoamApi.request('GET', '/v1/ensembles').then(() => true, e => {
        if (e.status === 404) return false;
        throw e;
      });
      state.ensembles = state.caps.ensembles ? null : [];
      $('record-box').hidden = !state.caps.ensembles;
      buildCreateForm();
      await refreshList();
      say('conn-state', `connected to ${FoamApi.base()}`);
      $('work').hidden = false;
      clearInterval(state.timer);
      state.timer = setInterval(() => { if (!document.hidden) refreshList().catch(() => {}); }, 2000);
    } catch (e) {
      say('conn-state', 'not connected');
      $('work').hidden = true;
      clearInterval(state.timer);
      if (e.status === 401) e.field = 'token';
      else if (e.status === 0) e.field = 'server';
      showError(form, e, 'conn-err');
    }
  }

  /* ---- the create form, built from GET /v1/models ---- */

  function field(name, label, input, doc) {
    const wrap = document.createElement('div');
    wrap.className = 'field';
    const l = document.createElement('label');
    l.textContent = label;
    input.name = name;
    input.id = 'f-' + name;
    l.htmlFor = input.id;
    const err = document.createElement('span');
    err.className = 'err';
    err.dataset.for = name;
    err.hidden = true;
    err.setAttribute('role', 'alert');
    wrap.append(l, input);
    if (doc) { const d = document.createElement('small'); d.textContent = doc; wrap.append(d); }
    wrap.append(err);
    return wrap;
  }

  function select(values, def) {
    const s = document.createElement('select');
    for (const v of values) {
      const o = document.createElement('option');
      o.value = o.textContent = v;
      if (v === def) o.selected = true;
      s.append(o);
    }
    return s;
  }

  function optionInput(o) {
    if (o.choices) return select(o.choices, o.default);
    const i = document.createElement('input');
    if (o.type === 'boolean') {
      i.type = 'checkbox';
      i.checked = o.default === 'true';
    } else if (o.type === 'integer' || o.type === 'number') {
      i.type = 'number';
      if (o.min !== undefined) i.min = o.min;
      if (o.max !== undefined) i.max = o.max;
      i.step = o.type === 'integer' ? '1' : 'any';
      i.placeholder = o.default !== undefined ? `default ${o.default}` : '';
    } else if (o.type === 'histogram') {
      i.type = 'text';
      i.placeholder = 'side:count, e.g. 5:100, 6:800, 7:100';
    } else {
      i.type = 'text';
      i.placeholder = o.default || '';
    }
    i.dataset.type = o.type;
    return i;
  }

  function buildCreateForm() {
    const form = $('create');
    const model = select(state.models.map(m => m.name), 'meanfield');
    const box = $('create-fields');
    box.replaceChildren(field('model', 'model', model));
    const rest = document.createElement('div');
    box.append(rest);
    const fill = () => {
      const m = state.models.find(x => x.name === model.value);
      const cells = document.createElement('input');
      cells.type = 'number'; cells.min = '1'; cells.step = '1'; cells.value = '10000';
      const seed = document.createElement('input');
      seed.type = 'number'; seed.min = '0'; seed.step = '1'; seed.placeholder = 'random';
      rest.replaceChildren(field('preset', 'preset', select(m.presets, m.presets[0])),
                           field('cells', 'cells', cells), field('seed', 'seed', seed),
                           ...m.options.map(o => field(o.name, o.name, optionInput(o), o.doc)));
      clearErrors(form);
    };
    model.addEventListener('change', fill);
    fill();
  }

  /* "5:100, 6:800" (or a JSON object) -> {"5":100,"6":800}; anything else is passed on as
   * text, so the server's own message explains what is wrong with it. */
  function parseHistogram(text) {
    text = text.trim();
    if (text.startsWith('{')) { try { return JSON.parse(text); } catch (e) { return text; } }
    const out = {};
    for (const part of text.split(/[\s,;]+/).filter(Boolean)) {
      const m = /^(-?\d+)\s*[:=]\s*(-?[\d.eE+-]+)$/.exec(part);
      if (!m) return text;
      out[m[1]] = Number(m[2]);
    }
    return out;
  }

  function formBody(form) {
    const body = {};
    for (const i of form.querySelectorAll('[name]')) {
      if (i.type === 'checkbox') { if (i.checked) body[i.name] = true; continue; }
      if (i.value === '') continue;
      if (i.dataset.type === 'histogram') body[i.name] = parseHistogram(i.value);
      else if (i.type === 'number') body[i.name] = Number(i.value);
      else body[i.name] = i.value;
    }
    return body;
  }

  async function create(ev) {
    ev.preventDefault();
    const form = $('create');
    clearErrors(form);
    const btn = $('create-btn');
    btn.disabled = true;
    try {
      const body = formBody(form);
      if (state.caps.ensembles && $('r-every').value !== '') { /* blank: no series, the fallback */
        const num = id => $(id).value === '' ? undefined : Number($(id).value);
        body.record = { every: num('r-every'), from: 0, to: num('r-to'), K: num('r-K') };
      }
      const s = await FoamApi.request('POST', '/v1/sessions', body);
      record(s.id).series = !!body.record;
      await refreshList();
      openSession(s.id);
    } catch (e) {
      showError(form, e, 'create-err');
    } finally {
      btn.disabled = false;
    }
  }

  /* ---- the session list ---- */

  function progressText(s) {
    const op = s.operation;
    if (state.jobs.has(s.id)) return 'recording';
    if (!op) return s.absorbed ? 'absorbed' : 'idle';
    if (op.state !== 'running') return op.state + (op.stop ? ` (${op.stop})` : '');
    const frac = op.target_ruptures ? op.ruptures_done / op.target_ruptures : null;
    return 'running' + (frac !== null ? ` ${Math.round(frac * 100)}%` : '') +
           (op.eta_seconds ? `, ${op.eta_seconds.toFixed(1)} s left` : '');
  }

  async function refreshList() {
    const seq = ++state.listSeq;
    const l = await FoamApi.request('GET', '/v1/sessions');
    if (seq !== state.listSeq) return;
    state.sessions = l.sessions;
    const tb = $('sessions').tBodies[0];
    tb.replaceChildren();
    for (const s of l.sessions) {
      const tr = tb.insertRow();
      tr.dataset.id = s.id;
      if (s.id === state.selected) tr.className = 'sel';
      const overlayOf = [...state.records].find(([, r]) => r.overlay === s.id);
      const cells = [s.id, `${s.model} ${s.preset}` + (overlayOf ? ' (overlay)' : ''),
                     fmtNum(s.cells), fmtNum(s.time), progressText(s)];
      for (const c of cells) tr.insertCell().textContent = c;
      const act = tr.insertCell();
      const open = button('open', () => openSession(s.id), `open session ${s.id}`);
      const del = button('delete', () => remove(s.id), `delete session ${s.id}`);
      act.append(open, del);
    }
    $('no-sessions').hidden = l.sessions.length > 0;
    const cur = l.sessions.find(s => s.id === state.selected);
    if (state.view !== 'session') return refreshEnsembles();
    if (cur) showSession(cur);
    else if (state.selected) { state.selected = ''; $('session').hidden = true; }
    /* a step run by someone else (foamctl, another tab): follow its series */
    if (cur && cur.busy && record(cur.id).series && !state.jobs.has(cur.id)) {
      await readSeries(cur.id);
      redraw();
    }
    if (state.ensembles && state.ensembles.length) await refreshEnsembles();
  }

  function button(text, fn, label) {
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = text;
    if (label) b.setAttribute('aria-label', label);
    b.addEventListener('click', fn);
    return b;
  }

  function fmtNum(v) {
    if (typeof v !== 'number') return '';
    return Number.isInteger(v) ? String(v) : String(+v.toPrecision(5));
  }

  async function remove(id) {
    clearErrors($('list-box'));
    try {
      const job = state.jobs.get(id);
      if (job) job.cancelled = true;
      await FoamApi.request('DELETE', `/v1/sessions/${id}`);
      state.records.delete(id);
      await refreshList();
    } catch (e) {
      showError($('list-box'), e, 'list-err');
    }
  }

  /* ---- one session ---- */

  function record(id) {
    if (!state.records.has(id)) state.records.set(id, { points: [], overlay: '' });
    return state.records.get(id);
  }

  async function readPoint(id) {
    const [h, g] = await Promise.all([FoamApi.request('GET', `/v1/sessions/${id}/histogram`),
                                      FoamApi.request('GET', `/v1/sessions/${id}/gel`)]);
    return { t: h.time, ruptures: h.ruptures, cells: h.cells, fractions: h.fractions,
             gel: g.gel_fraction };
  }

  /* The session's series as the page's points (replacing what it had). */
  async function readSeries(id) {
    const sr = await FoamApi.request('GET', `/v1/sessions/${id}/series`);
    const rec = record(id);
    rec.points = sr.t.map((t, i) => {
      const fractions = {};
      for (let n = 3; n <= sr.K; n++) if (sr['p' + n] && sr['p' + n][i] !== null) fractions[n] = sr['p' + n][i];
      return { t, cells: sr.cells[i], gel: sr.gel_fraction[i], fractions };
    });
    rec.times = sr.times;
    rec.K = sr.K;
    return rec;
  }

  function addPoint(rec, p) {
    const last = rec.points[rec.points.length - 1];
    if (last && last.ruptures === p.ruptures && last.t === p.t) return;
    rec.points.push(p);
  }

  async function openSession(id) {
    state.selected = id;
    state.view = 'session';
    $('step').hidden = false;
    $('paths-label').hidden = true;
    $('overlay-btn').hidden = false;
    for (const tr of $('sessions').tBodies[0].rows) tr.className = tr.dataset.id === id ? 'sel' : '';
    const s = state.sessions.find(x => x.id === id);
    $('session').hidden = false;
    clearErrors($('session'));
    if (s) showSession(s);
    const rec = record(id);
    try {
      /* a session this page did not create: it has a series if GET .../series answers */
      if (rec.series === undefined && state.caps.ensembles)
        rec.series = await readSeries(id).then(() => true, e => { if (e.status === 404) return false; throw e; });
      if (rec.series) await readSeries(id);
      else if (!rec.points.length) addPoint(rec, await readPoint(id));
    } catch (e) { showError($('session'), e, 'step-err'); }
    $('points-box').hidden = !!rec.series;
    $('snap-img').hidden = true;
    $('snap-img').removeAttribute('src');
    redraw();
    if (s && s.options && s.options.geometry) snapshot();
  }

  function showSession(s) {
    say('s-title', `${s.id}: ${s.model} ${s.preset}, ${s.initial_cells} cells, seed ${s.seed}`);
    say('s-state', `t = ${fmtNum(s.time)}, ${s.ruptures} ruptures, ${fmtNum(s.cells)} cells, ` +
        `gel fraction ${fmtNum(s.gel_fraction)}; ${progressText(s)}`);
    const net = s.model === 'network';
    $('snap-box').hidden = !net;
    $('snap-note').hidden = !net || (s.options && s.options.geometry);
    $('snap-btn').disabled = !(s.options && s.options.geometry);
    $('overlay-btn').disabled = s.model === 'kinetic' || state.jobs.has(s.id) || state.overlays.has(s.id);
    $('cancel-btn').disabled = !(state.jobs.has(s.id) || s.busy);
    $('run-btn').disabled = state.jobs.has(s.id);
  }

  const sleep = ms => new Promise(r => setTimeout(r, ms));

  /* Step id to `target` (a time, or a number of ruptures to add) in `k` requests, reading a
   * point after each; onPoint is called with every new point. */
  async function stepRecording(id, mode, target, k, onPoint, onProgress) {
    const job = { cancelled: false };
    state.jobs.set(id, job);
    try {
      const s0 = await FoamApi.request('GET', `/v1/sessions/${id}`);
      const rec = record(id);
      addPoint(rec, await readPoint(id));
      let done = 0;
      for (let i = 1; i <= k && !job.cancelled; i++) {
        const body = { wait: false };
        if (mode === 'time') body.until_time = s0.time + (target - s0.time) * i / k;
        else { const upto = Math.round(target * i / k); body.ruptures = upto - done; done = upto; }
        if (body.ruptures === 0) continue;
        const from = rec.points[rec.points.length - 1].t;
        let s = await FoamApi.request('POST', `/v1/sessions/${id}/step`, body);
        while (s.busy && !job.cancelled) {
          /* the published snapshot's time, or the operation's ruptures, against this piece */
          const op = s.operation || {};
          const f = body.until_time !== undefined ? (s.time - from) / (body.until_time - from)
                  : op.target_ruptures ? op.ruptures_done / op.target_ruptures : 0;
          onProgress(i, k, s, Math.min(1, Math.max(0, f || 0)));
          await sleep(100);
          s = await FoamApi.request('GET', `/v1/sessions/${id}`);
        }
        const p = await readPoint(id);
        addPoint(rec, p);
        onPoint(p, i, k);
        if (s.absorbed) break;
      }
    } finally {
      state.jobs.delete(id);
    }
  }

  /* One step request; the series is read while it runs (the server records as it goes). */
  async function stepSeries(id, mode, target, onProgress) {
    const job = { cancelled: false };
    state.jobs.set(id, job);
    try {
      const body = { wait: false };
      if (mode === 'time') body.until_time = target;
      else body.ruptures = target;
      const s0 = await FoamApi.request('GET', `/v1/sessions/${id}`);
      let s = await FoamApi.request('POST', `/v1/sessions/${id}/step`, body);
      while (s.busy) {
        const op = s.operation || {};
        onProgress(mode === 'time' ? (s.time - s0.time) / (target - s0.time)
                   : op.target_ruptures ? op.ruptures_done / op.target_ruptures : 0, s);
        await readSeries(id);
        if (id === state.selected) redraw();
        await sleep(250);
        s = await FoamApi.request('GET', `/v1/sessions/${id}`);
      }
      await readSeries(id);
    } finally {
      state.jobs.delete(id);
    }
  }

  async function run(ev) {
    ev.preventDefault();
    const form = $('step');
    clearErrors(form);
    const id = state.selected;
    const mode = form.querySelector('[name="mode"]:checked').value;
    const target = Number($('target').value);
    const k = Math.max(1, Math.min(1000, Math.round(Number($('points').value) || 1)));
    /* the form names its target after the API's field, so a 422 lands next to it */
    $('target').name = mode === 'time' ? 'until_time' : 'ruptures';
    $('run-btn').disabled = true;
    $('cancel-btn').disabled = false;
    const bar = $('progress');
    bar.value = 0;
    try {
      if (record(id).series) {
        await stepSeries(id, mode, target, (f, s) => {
          const op = s.operation || {};
          bar.value = Math.min(1, Math.max(0, f || 0));
          say('s-state', `t = ${fmtNum(s.time)}: ${op.ruptures_done || 0} ruptures done, ` +
              `${(op.elapsed_seconds || 0).toFixed(1)} s` + (op.eta_seconds ? `, ${op.eta_seconds.toFixed(1)} s left` : ''));
        });
        bar.value = 1;
        if (id === state.selected) redraw();
        return;
      }
      await stepRecording(id, mode, target, k, (p, i, n) => {
        bar.value = i / n;
        if (id === state.selected) redraw();
      }, (i, n, s, f) => {
        const op = s.operation || {};
        bar.value = (i - 1 + f) / n;
        say('s-state', `point ${i}/${n}: ${op.ruptures_done || 0} ruptures done, ` +
            `${(op.elapsed_seconds || 0).toFixed(1)} s`);
      });
      bar.value = 1;
    } catch (e) {
      showError(form, e, 'step-err');
    } finally {
      $('run-btn').disabled = false;
      $('cancel-btn').disabled = true;
      refreshList().catch(() => {});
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

  /* A kinetic session from the same start, stepped to the times of this session's points. */
  async function overlay() {
    const id = state.selected;
    const s = state.sessions.find(x => x.id === id);
    const rec = record(id);
    clearErrors($('session'));
    $('overlay-btn').disabled = true;
    state.overlays.add(id);
    try {
      const body = { model: 'kinetic', preset: s.preset, cells: s.initial_cells };
      if (s.options && s.options.histogram) body.histogram = s.options.histogram;
      if (rec.series) body.record = { times: rec.times, K: rec.K };
      const k = await FoamApi.request('POST', '/v1/sessions', body);
      rec.overlay = k.id;
      const krec = record(k.id);
      krec.series = !!rec.series;
      if (rec.series) { /* one step to the chain's last time; the server records the rest */
        const last = rec.points[rec.points.length - 1].t;
        let st = await FoamApi.request('POST', `/v1/sessions/${k.id}/step`, { until_time: last, wait: false });
        while (st.busy) { /* the dashed curves grow as the server records */
          await readSeries(k.id);
          if (id === state.selected) redraw();
          await sleep(250);
          st = await FoamApi.request('GET', `/v1/sessions/${k.id}`);
        }
        await readSeries(k.id);
        if (id === state.selected) redraw();
        await refreshList();
        return;
      }
      addPoint(krec, await readPoint(k.id));
      for (const p of rec.points) {
        if (p.t <= 0) continue;
        let st = await FoamApi.request('POST', `/v1/sessions/${k.id}/step`, { until_time: p.t, wait: false });
        while (st.busy) { await sleep(100); st = await FoamApi.request('GET', `/v1/sessions/${k.id}`); }
        addPoint(krec, await readPoint(k.id));
        if (id === state.selected) redraw();
      }
      await refreshList();
    } catch (e) {
      showError($('session'), e, 'overlay-err');
    } finally {
      state.overlays.delete(id);
      $('overlay-btn').disabled = false;
    }
  }

  async function snapshot() {
    const id = state.selected;
    clearErrors($('snap-box'));
    try {
      const svg = await FoamApi.request('GET', `/v1/sessions/${id}/snapshot.svg`);
      const img = $('snap-img');
      if (img.src) URL.revokeObjectURL(img.src);
      img.src = URL.createObjectURL(new Blob([svg], { type: 'image/svg+xml' }));
      img.hidden = false;
      $('snap-dl').disabled = false;
      state.snapSvg = svg;
    } catch (e) {
      showError($('snap-box'), e, 'snap-err');
    }
  }

  /* ---- plots ---- */

  function plotSpecs() {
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
    const chosen = distributionPoints(pts);
    const ramp = ['#4575b4', '#1a9850', '#b8860b', '#f46d43', '#d73027', '#762a83'];
    const distribution = {
      xLabel: 'sides n', yLabel: 'fraction of cells', yLog: $('dist-log').checked, xInteger: true,
      series: chosen.map((p, i) => ({
        name: `t = ${fmtNum(p.t)}`, color: ramp[i % ramp.length], marks: true,
        points: Object.keys(p.fractions || {}).map(Number).sort((a, b) => a - b)
          .filter(n => n <= 40).map(n => [n, p.fractions[n]]),
      })),
    };
    return { fractions, gel, distribution, pts, kpts, chosen };
  }

  /* The points nearest to the times typed in (or four spread over the record). */
  function distributionPoints(pts) {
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

  function redraw() {
    if (state.view === 'ensemble') return redrawEnsemble();
    if (!state.selected) return;
    const sp = plotSpecs();
    const ms = FoamPlot.draw($('plot-fractions'), sp.fractions) + FoamPlot.draw($('plot-gel'), sp.gel) +
               FoamPlot.draw($('plot-distribution'), sp.distribution);
    say('plot-note', (record(state.selected).series
      ? `${sp.pts.length} points of the session's series (recorded by the server)`
      : `${sp.pts.length} points recorded by this page (stepped in pieces: no series on the server)`) +
      `; plots drawn in ${ms.toFixed(1)} ms`);
  }

  function csvOf(which) {
    if (state.view === 'ensemble') {
      const r = state.ensemble.result;
      if (which !== 'distribution') return r ? FoamEnsemble.csv(r) : '';
      const pts = distributionPoints(ensemblePoints(r));
      const ns = [...new Set(pts.flatMap(p => Object.keys(p.fractions).map(Number)))].sort((a, b) => a - b);
      return FoamPlot.csv(['n', ...pts.map(p => 't=' + p.t)], ns.map(n => [n, ...pts.map(p => p.fractions[n])]));
    }
    const sp = plotSpecs();
    /* the kinetic point at a chain point's time (the same recording time, to rounding) */
    const kt = { get: t => sp.kpts.find(k => Math.abs(k.t - t) <= 1e-9 * Math.max(1, t)) };
    kt.has = t => kt.get(t) !== undefined;
    if (which === 'fractions')
      return FoamPlot.csv(['t', 'ruptures', 'cells', ...NS.map(n => 'f' + n), ...(sp.kpts.length ? NS.map(n => 'kinetic_f' + n) : [])],
        sp.pts.map(p => [p.t, p.ruptures, p.cells, ...NS.map(n => p.fractions[n] || 0),
                         ...(sp.kpts.length ? NS.map(n => kt.has(p.t) ? (kt.get(p.t).fractions[n] || 0) : '') : [])]));
    if (which === 'gel')
      return FoamPlot.csv(['t', 'ruptures', 'gel_fraction', ...(sp.kpts.length ? ['kinetic_gel_fraction'] : [])],
        sp.pts.map(p => [p.t, p.ruptures, p.gel, ...(sp.kpts.length ? [kt.has(p.t) ? kt.get(p.t).gel : ''] : [])]));
    const ns = [...new Set(sp.chosen.flatMap(p => Object.keys(p.fractions).map(Number)))].sort((a, b) => a - b);
    return FoamPlot.csv(['n', ...sp.chosen.map(p => 't=' + p.t)], ns.map(n => [n, ...sp.chosen.map(p => p.fractions[n] || 0)]));
  }

  /* ---- ensembles ---- */

  function ensembleProgress(e) {
    if (e.state !== 'running' && e.state !== 'queued') return e.state + (e.error ? `: ${e.error}` : '');
    const total = e.replicas * e.times;
    return `${e.state} ${total ? Math.floor(100 * e.points_done / total) : 0}%` +
           (typeof e.eta_seconds === 'number' && e.state === 'running' ? `, ${e.eta_seconds.toFixed(1)} s left` : '');
  }

  async function refreshEnsembles() {
    const box = $('ens-box');
    if (!state.caps.ensembles) {
      $('ens-form').hidden = true;
      showError(box, { detail: 'this server has no ensembles API (a foamd without /v1/ensembles)' }, 'ens-list-err');
      return;
    }
    $('ens-form').hidden = false;
    let l;
    try {
      l = await FoamApi.request('GET', '/v1/ensembles');
    } catch (e) {
      showError(box, e, 'ens-list-err');
      return;
    }
    state.ensembles = l.ensembles;
    const tb = $('ensembles').tBodies[0];
    tb.replaceChildren();
    for (const e of l.ensembles) {
      const tr = tb.insertRow();
      tr.dataset.id = e.id;
      if (state.view === 'ensemble' && state.ensemble.id === e.id) tr.className = 'sel';
      for (const c of [e.id, `${e.model} ${e.preset}`, e.replicas, ensembleProgress(e)]) tr.insertCell().textContent = c;
      const act = tr.insertCell();
      act.append(button('open', () => openEnsemble(e.id), `open ensemble ${e.id}`),
                 button('delete', () => removeEnsemble(e.id), `delete ensemble ${e.id}`));
    }
    const cur = l.ensembles.find(e => state.view === 'ensemble' && e.id === state.ensemble.id);
    if (cur) showEnsemble(cur);
  }

  async function createEnsemble(ev) {
    ev.preventDefault();
    const form = $('ens-form');
    clearErrors(form);
    clearErrors($('create'));
    const body = formBody($('create'));
    const num = id => $(id).value === '' ? undefined : Number($(id).value);
    body.replicas = num('e-replicas');
    body.times = { from: num('e-from'), to: num('e-to'), every: num('e-every') };
    body.paths = $('e-paths').checked;
    $('ens-btn').disabled = true;
    try {
      const e = await FoamApi.request('POST', '/v1/ensembles', body);
      await refreshEnsembles();
      openEnsemble(e.id);
    } catch (e) {
      /* the model fields are the create form's: their messages go there */
      if (e.field && $('create').querySelector(`[name="${e.field}"]`)) showError($('create'), e, 'ens-err');
      else showError(form, e, 'ens-err');
    } finally {
      $('ens-btn').disabled = false;
    }
  }

  async function openEnsemble(id) {
    state.view = 'ensemble';
    state.ensemble = { id, result: null };
    state.selected = '';
    for (const tr of $('sessions').tBodies[0].rows) tr.className = '';
    for (const tr of $('ensembles').tBodies[0].rows) tr.className = tr.dataset.id === id ? 'sel' : '';
    $('session').hidden = false;
    $('step').hidden = true;
    $('snap-box').hidden = true;
    $('overlay-btn').hidden = true;
    clearErrors($('session'));
    const e = state.ensembles.find(x => x.id === id);
    if (e) showEnsemble(e);
    redraw();
  }

  async function showEnsemble(e) {
    say('s-title', `${e.id}: ensemble of ${e.replicas} ${e.model} ${e.preset}, ${e.cells} cells, seed ${e.seed}`);
    say('s-state', `${e.times} times; ${ensembleProgress(e)}`);
    $('paths-label').hidden = !e.paths;
    const ens = state.ensemble;
    if (e.state === 'done' && !ens.result && !ens.loading) {
      ens.loading = true;
      try {
        ens.result = await FoamApi.request('GET', e.result);
        if (state.ensemble === ens) redraw();
      } catch (err) {
        showError($('session'), err, 'step-err');
      }
    }
  }

  async function removeEnsemble(id) {
    try {
      await FoamApi.request('DELETE', `/v1/ensembles/${id}`);
      if (state.view === 'ensemble' && state.ensemble.id === id) { state.view = 'session'; $('session').hidden = true; }
      await refreshEnsembles();
    } catch (e) {
      showError($('ens-box'), e, 'ens-list-err');
    }
  }

  /* An ensemble's mean at each time as the points the distribution plot takes. */
  function ensemblePoints(r) {
    const t = r.mean.t || r.times;
    return t.map((ti, i) => {
      const fractions = {};
      for (const k of Object.keys(r.mean)) if (/^p\d+$/.test(k) && r.mean[k][i] !== null) fractions[k.slice(1)] = r.mean[k][i];
      return { t: ti, fractions };
    });
  }

  function redrawEnsemble() {
    const r = state.ensemble.result;
    const empty = { xLabel: 't', yLabel: '', series: [], empty: 'waiting for the ensemble to finish' };
    if (!r) {
      for (const w of ['fractions', 'gel', 'distribution']) FoamPlot.draw($('plot-' + w), empty);
      return;
    }
    const paths = $('show-paths').checked;
    const chosen = distributionPoints(ensemblePoints(r));
    const ramp = ['#4575b4', '#1a9850', '#b8860b', '#f46d43', '#d73027', '#762a83'];
    const ms = FoamPlot.draw($('plot-fractions'), FoamEnsemble.fractionsSpec(r, NS, COLORS, paths)) +
      FoamPlot.draw($('plot-gel'), FoamEnsemble.gelSpec(r, paths)) +
      FoamPlot.draw($('plot-distribution'), {
        xLabel: 'sides n', yLabel: `mean fraction of cells (${r.replicas} replicas)`, yLog: $('dist-log').checked, xInteger: true,
        series: chosen.map((p, i) => ({ name: `t = ${fmtNum(p.t)}`, color: ramp[i % ramp.length], marks: true,
          points: Object.keys(p.fractions).map(Number).sort((a, b) => a - b).map(n => [n, p.fractions[n]]) })),
      });
    say('plot-note', `mean of ${r.replicas} replicas at ${(r.mean.t || r.times).length} times, ` +
        `band +-1 standard error; plots drawn in ${ms.toFixed(1)} ms`);
  }

  function wireExports() {
    for (const which of ['fractions', 'distribution', 'gel']) {
      const svg = $('plot-' + which);
      const name = () => `${state.view === 'ensemble' ? state.ensemble.id : state.selected}-${which}`;
      $(`${which}-csv`).addEventListener('click', () =>
        FoamPlot.download(name() + '.csv', new Blob([csvOf(which)], { type: 'text/csv' })));
      $(`${which}-svg`).addEventListener('click', () =>
        FoamPlot.download(name() + '.svg', new Blob([FoamPlot.source(svg)], { type: 'image/svg+xml' })));
      $(`${which}-png`).addEventListener('click', async () => {
        try { FoamPlot.download(name() + '.png', await FoamPlot.png(svg)); }
        catch (e) { say('plot-note', e.message); }
      });
    }
    $('snap-dl').addEventListener('click', () =>
      FoamPlot.download(`${state.selected}-snapshot.svg`, new Blob([state.snapSvg], { type: 'image/svg+xml' })));
  }

  /* ---- start ---- */

  function init() {
    $('server').value = FoamApi.base() === window.location.origin ? '' : FoamApi.base();
    $('server').placeholder = window.location.origin;
    $('token').value = FoamApi.token();
    $('connect').addEventListener('submit', ev => { ev.preventDefault(); connect(); });
    $('create').addEventListener('submit', create);
    $('step').addEventListener('submit', run);
    $('cancel-btn').addEventListener('click', cancel);
    $('overlay-btn').addEventListener('click', overlay);
    $('snap-btn').addEventListener('click', snapshot);
    $('dist-log').addEventListener('change', redraw);
    $('show-paths').addEventListener('change', redraw);
    $('ens-form').addEventListener('submit', createEnsemble);
    $('ens-box').addEventListener('toggle', () => { if ($('ens-box').open) refreshEnsembles(); });
    $('dist-times').addEventListener('change', redraw);
    for (const r of document.querySelectorAll('[name="mode"]'))
      r.addEventListener('change', () => {
        const time = $('mode-time').checked;
        $('target-label').textContent = time ? 'until time t' : 'ruptures to add';
        $('target').value = time ? '0.9' : '5000';
        $('target').step = time ? 'any' : '1';
      });
    /* editing a control clears its message */
    for (const f of ['connect', 'create', 'step', 'ens-form'])
      $(f).addEventListener('input', ev => {
        const n = ev.target.name;
        ev.target.removeAttribute('aria-invalid');
        for (const e of $(f).querySelectorAll(`.err[data-for="${n}"]`)) { e.textContent = ''; e.hidden = true; }
      });
    wireExports();
    connect();
  }

  init();
})();
