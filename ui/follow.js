/* follow.js -- a session followed live: its event stream while the stream holds, polling
 * GET /v1/sessions/ID while it does not (and reconnecting meanwhile, FoamLive). One follower per
 * session, shared by everything on the page that watches it: the session shown, a step this
 * page runs on it, a kinetic overlay being computed.
 *
 * FoamFollow.follow(id, listener) -> { stop() }; the listener's callbacks, each optional:
 *   sync()       read what came before: the stream (re)opened or reset, or it went down, or a
 *                poll found a step running (polling brings no points: read the series again)
 *   point(ev)    a series point recorded ("point" event: index, time, t, cells, p3, ...)
 *   progress(p)  a step's progress {state, done, target, ruptures, time, cells, gel_fraction}
 *                ("progress" event, or the same fields made from a polled session)
 *   end(p)       a step ended (as progress, with stop)
 *   closed()     the session is gone (deleted)
 * FoamFollow.ready(id) resolves once the stream answers or is known down, so a step posted after
 * it misses no event; ends(id) counts the step ends seen and ended(id, n) resolves once more
 * than n were seen (or the session is gone). */
'use strict';

const FoamFollow = (() => {
  const POLL_MS = 400;
  const hubs = new Map();

  function emit(h, what, arg) {
    for (const l of [...h.listeners]) if (l[what]) l[what](arg);
  }

  function settle(h) {
    h.known = true;
    for (const r of h.readyWaiters.splice(0)) r();
  }

  /* A step ended (p: its last progress, or null when the session is gone); polled: the end
   * was seen by a poll sent at time `sent`, which can only vouch for waiters older than it. */
  function endSeen(h, p, sent) {
    let seen = h.busy || sent === undefined;
    h.busy = false;
    h.endWaiters = h.endWaiters.filter(w => {
      if (sent !== undefined && w.since > sent) return true;
      seen = true;
      w.resolve();
      return false;
    });
    if (!seen) return;
    h.ends++;
    if (p) emit(h, 'end', p);
  }

  function gone(h) {
    if (h.dead) return;
    h.dead = true;
    stopPoll(h);
    endSeen(h, null);
    for (const w of h.endWaiters.splice(0)) w.resolve();
    emit(h, 'closed');
  }

  /* ---- polling, while the stream is down ---- */

  function asProgress(s) {
    const op = s.operation || {};
    return { state: op.state || 'idle', done: op.ruptures_done || 0, target: op.target_ruptures,
             stop: op.stop, ruptures: s.ruptures, time: s.time, cells: s.cells, gel_fraction: s.gel_fraction };
  }

  async function poll(h) {
    h.poll = 0;
    const sent = performance.now();
    try {
      const s = await FoamApi.request('GET', `/v1/sessions/${h.id}`);
      if (h.up || h.dead || !hubs.has(h.id)) return;
      const p = asProgress(s);
      if (s.busy) {
        h.busy = true;
        emit(h, 'progress', p);
        emit(h, 'sync');
      } else if (h.busy || h.endWaiters.length) {
        endSeen(h, p, sent);
      }
    } catch (e) {
      if (e.status === 404) return gone(h);
    }
    if (!h.up && !h.dead && hubs.get(h.id) === h) h.poll = setTimeout(() => poll(h), POLL_MS);
  }

  function startPoll(h) { if (!h.poll && !h.dead) h.poll = setTimeout(() => poll(h), POLL_MS); }
  function stopPoll(h) { clearTimeout(h.poll); h.poll = 0; }

  /* ---- the stream ---- */

  function hub(id) {
    let h = hubs.get(id);
    if (h) return h;
    h = { id, listeners: new Set(), up: false, known: false, dead: false, busy: false,
          readyWaiters: [], ends: 0, endWaiters: [], poll: 0 };
    hubs.set(id, h);
    h.live = FoamLive.watch(`/v1/sessions/${id}/events`, {
      open() { h.up = true; stopPoll(h); settle(h); emit(h, 'sync'); },
      event(type, d) {
        if (type === 'point') emit(h, 'point', d);
        else if (type === 'progress') { h.busy = d.state === 'running'; emit(h, 'progress', d); }
        else if (type === 'end') endSeen(h, d);
        else if (type === 'reset') emit(h, 'sync');
        else if (type === 'closed') gone(h);
      },
      down(err, final) {
        const was = h.up || !h.known;
        h.up = false;
        settle(h);
        startPoll(h);
        if (was) emit(h, 'sync');
        if (final) h.live = null;
      },
      done() { h.up = false; gone(h); },
    });
    return h;
  }

  function follow(id, listener) {
    const h = hub(id);
    h.listeners.add(listener);
    return {
      stop() {
        h.listeners.delete(listener);
        if (h.listeners.size || hubs.get(id) !== h) return;
        hubs.delete(id);
        stopPoll(h);
        if (h.live) h.live.close();
        for (const w of h.endWaiters.splice(0)) w.resolve();
      },
    };
  }

  function ready(id) {
    const h = hubs.get(id);
    if (!h || h.known) return Promise.resolve();
    return new Promise(r => h.readyWaiters.push(r));
  }

  function ends(id) { const h = hubs.get(id); return h ? h.ends : 0; }

  function ended(id, n) {
    const h = hubs.get(id);
    if (!h || h.dead || h.ends > n) return Promise.resolve();
    return new Promise(resolve => {
      h.endWaiters.push({ since: performance.now(), resolve });
      if (!h.up) startPoll(h);
    });
  }

  /* whether id's stream is open (the browser test reads it through the page's note) */
  function streaming(id) { const h = hubs.get(id); return !!(h && h.up); }

  return { follow, ready, ends, ended, streaming };
})();
