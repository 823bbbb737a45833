/* ensemble-panel.js -- the ensembles panel: R runs of the create form's model, reduced by the
 * server (POST /v1/ensembles) to the mean and standard error at the given times. The list,
 * run, cancel and delete; the ensemble shown follows its event stream (GET .../events:
 * "progress" after each replica, "end", then the stream ends), polling only while the stream
 * is down, and its result is read and plotted once it is done. */
'use strict';

const FoamEnsemblePanel = (() => {
  const { $, say, button, clearErrors, showError } = FoamDom;
  const { state } = FoamState;
  const POLL_MS = 1000;
  let watched = null; /* { id, live, timer } the stream of the ensemble shown, while it runs */

  const active = e => e.state === 'queued' || e.state === 'running';

  function progressText(e) {
    if (!active(e)) return e.state + (e.error ? `: ${e.error}` : '');
    const total = e.replicas * e.times;
    return `${e.state} ${total ? Math.floor(100 * e.points_done / total) : 0}%` +
           (typeof e.eta_seconds === 'number' && e.state === 'running' ? `, ${e.eta_seconds.toFixed(1)} s left` : '');
  }

  function shownId() { return state.view === 'ensemble' ? state.ensemble.id : ''; }

  function row(tb, e) {
    const tr = tb.insertRow();
    tr.dataset.id = e.id;
    if (shownId() === e.id) tr.className = 'sel';
    for (const c of [e.id, `${e.model} ${e.preset}`, e.replicas, progressText(e)]) tr.insertCell().textContent = c;
    const act = tr.insertCell();
    act.append(button('open', () => open(e.id), `open ensemble ${e.id}`));
    if (active(e)) act.append(button('cancel', () => cancel(e.id), `cancel ensemble ${e.id}`));
    act.append(button('delete', () => remove(e.id), `delete ensemble ${e.id}`));
  }

  async function refresh() {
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
    for (const e of l.ensembles) row(tb, e);
    const cur = l.ensembles.find(e => e.id === shownId());
    if (cur) show(cur);
  }

  /* An ensemble's state e (from the list, a poll or an event): its row and, if shown, the panel. */
  function update(e) {
    const i = (state.ensembles || []).findIndex(x => x.id === e.id);
    if (i >= 0) state.ensembles[i] = e;
    const tr = $('ensembles').querySelector(`tr[data-id="${e.id}"]`);
    if (tr) { const tb = tr.parentElement, next = tr.nextSibling; tr.remove(); row(tb, e); tb.insertBefore(tb.lastChild, next); }
    if (e.id === shownId()) show(e);
  }

  async function create(ev) {
    ev.preventDefault();
    const form = $('ens-form');
    clearErrors(form);
    clearErrors($('create'));
    const body = FoamCreate.formBody($('create'));
    const num = id => $(id).value === '' ? undefined : Number($(id).value);
    body.replicas = num('e-replicas');
    body.times = { from: num('e-from'), to: num('e-to'), every: num('e-every') };
    body.paths = $('e-paths').checked;
    $('ens-btn').disabled = true;
    try {
      const e = await FoamApi.request('POST', '/v1/ensembles', body);
      await refresh();
      open(e.id);
    } catch (e) {
      /* the model fields are the create form's: their messages go there */
      if (e.field && $('create').querySelector(`[name="${e.field}"]`)) showError($('create'), e, 'ens-err');
      else showError(form, e, 'ens-err');
    } finally {
      $('ens-btn').disabled = false;
    }
  }

  /* ---- the ensemble shown, followed live ---- */

  function unwatch() {
    if (!watched) return;
    watched.live.close();
    clearTimeout(watched.timer);
    watched = null;
  }

  function watch(id) {
    if (watched && watched.id === id) return;
    unwatch();
    const w = { id, timer: 0, live: null };
    const poll = async () => {
      w.timer = 0;
      try {
        const e = await FoamApi.request('GET', `/v1/ensembles/${id}`);
        if (watched !== w) return;
        update(e);
        if (active(e)) w.timer = setTimeout(poll, POLL_MS);
        else unwatch();
      } catch (e) {
        if (watched === w && e.status !== 404) w.timer = setTimeout(poll, POLL_MS);
      }
    };
    w.live = FoamLive.watch(`/v1/ensembles/${id}/events`, {
      open() { clearTimeout(w.timer); w.timer = 0; },
      event(type, d) {
        if (type === 'progress' || type === 'end') update(d);
        else if (type === 'reset') poll();
      },
      down() { if (!w.timer) w.timer = setTimeout(poll, POLL_MS); },
      done() { if (watched === w) watched = null; },
    });
    watched = w;
  }

  function open(id) {
    FoamStep.close();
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
    const e = (state.ensembles || []).find(x => x.id === id);
    if (e) show(e);
    FoamPlots.redraw();
  }

  /* The shown ensemble's state e; its result is read once it is done. An ensemble that has
   * ended never runs again, so an active state that arrives after its end (a list read sent
   * before the end, answered after it) is stale and ignored. */
  async function show(e) {
    const ens = state.ensemble;
    if (ens.id === e.id && ens.ended && active(e)) return;
    if (ens.id === e.id && !active(e)) ens.ended = true;
    say('s-title', `${e.id}: ensemble of ${e.replicas} ${e.model} ${e.preset}, ${e.cells} cells, seed ${e.seed}`);
    say('s-state', `${e.times} times; ${progressText(e)}`);
    $('paths-label').hidden = !e.paths;
    $('ens-cancel-btn').hidden = false;
    $('ens-cancel-btn').disabled = !active(e);
    if (active(e)) watch(e.id);
    if (e.state === 'done' && !ens.result && !ens.loading) {
      ens.loading = true;
      try {
        ens.result = await FoamApi.request('GET', e.result);
        if (state.ensemble === ens) FoamPlots.redraw();
      } catch (err) {
        showError($('session'), err, 'step-err');
      }
    }
  }

  /* Nothing of an ensemble shown any more (a session is shown instead). */
  function leave() {
    unwatch();
    $('ens-cancel-btn').hidden = true;
  }

  async function cancel(id) {
    clearErrors($('ens-box'));
    try {
      update(await FoamApi.request('POST', `/v1/ensembles/${id}/cancel`));
    } catch (e) {
      showError(id === shownId() ? $('session') : $('ens-box'), e, id === shownId() ? 'step-err' : 'ens-list-err');
    }
  }

  async function remove(id) {
    try {
      await FoamApi.request('DELETE', `/v1/ensembles/${id}`);
      if (id === shownId()) { leave(); state.view = 'session'; $('session').hidden = true; }
      await refresh();
    } catch (e) {
      showError($('ens-box'), e, 'ens-list-err');
    }
  }

  function init() {
    $('ens-form').addEventListener('submit', create);
    $('ens-box').addEventListener('toggle', () => { if ($('ens-box').open) refresh(); });
    $('ens-cancel-btn').addEventListener('click', () => cancel(shownId()));
  }

  return { init, refresh, leave };
})();
