/* sessions.js -- the list of the user's sessions (GET /v1/sessions, read again every
 * LIST_MS while the tab is visible): id, model, cells, time and state, with open and delete.
 * There is no event stream of the whole list: a step's live progress comes from the open
 * session's own stream (step.js); the list only has to keep up with sessions coming and going. */
'use strict';

const FoamSessions = (() => {
  const { $, fmtNum, button, clearErrors, showError } = FoamDom;
  const { state } = FoamState;
  const LIST_MS = 2000;
  let seq = 0, timer = 0;

  function progressText(s) {
    const op = s.operation;
    if (state.jobs.has(s.id)) return 'recording';
    if (!op) return s.absorbed ? 'absorbed' : 'idle';
    if (op.state !== 'running') return op.state + (op.stop ? ` (${op.stop})` : '');
    const frac = op.target_ruptures ? op.ruptures_done / op.target_ruptures : null;
    return 'running' + (frac !== null ? ` ${Math.round(frac * 100)}%` : '') +
           (op.eta_seconds ? `, ${op.eta_seconds.toFixed(1)} s left` : '');
  }

  function row(tb, s) {
    const tr = tb.insertRow();
    tr.dataset.id = s.id;
    if (s.id === state.selected) tr.className = 'sel';
    const overlayOf = [...state.records].some(([, r]) => r.overlay === s.id);
    for (const c of [s.id, `${s.model} ${s.preset}` + (overlayOf ? ' (overlay)' : ''),
                     fmtNum(s.cells), fmtNum(s.time), progressText(s)])
      tr.insertCell().textContent = c;
    tr.insertCell().append(button('open', () => FoamStep.open(s.id), `open session ${s.id}`),
                           button('delete', () => remove(s.id), `delete session ${s.id}`));
  }

  async function refresh() {
    const mine = ++seq;
    const l = await FoamApi.request('GET', '/v1/sessions');
    if (mine !== seq) return; /* an older answer than one shown already */
    state.sessions = l.sessions;
    const tb = $('sessions').tBodies[0];
    tb.replaceChildren();
    for (const s of l.sessions) row(tb, s);
    $('no-sessions').hidden = l.sessions.length > 0;
    if (state.view === 'session') {
      const cur = l.sessions.find(s => s.id === state.selected);
      if (cur) FoamStep.show(cur);
      else if (state.selected) FoamStep.close();
    }
    if (state.ensembles && state.ensembles.length) await FoamEnsemblePanel.refresh();
  }

  function start() {
    clearInterval(timer);
    timer = setInterval(() => { if (!document.hidden) refresh().catch(() => {}); }, LIST_MS);
  }
  function stop() { clearInterval(timer); }

  async function remove(id) {
    clearErrors($('list-box'));
    const chain = [...state.records].find(([, r]) => r.overlay === id);
    if (chain) { /* an overlay's own row: the overlay goes with it */
      await FoamOverlay.drop(chain[0]);
      return refresh().catch(e => showError($('list-box'), e, 'list-err'));
    }
    try {
      const job = state.jobs.get(id);
      if (job) job.cancelled = true;
      await FoamOverlay.drop(id);
      await FoamApi.request('DELETE', `/v1/sessions/${id}`);
      state.records.delete(id);
      await refresh();
    } catch (e) {
      showError($('list-box'), e, 'list-err');
    }
  }

  return { refresh, start, stop, progressText };
})();
