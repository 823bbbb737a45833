/* live.js -- one Server-Sent Events stream of foamd (GET /v1/sessions/ID/events or
 * /v1/ensembles/ID/events), read with fetch(), reconnected when it fails.
 *
 * Why fetch and not EventSource: EventSource cannot send an Authorization header, and on a
 * --tokens foamd the event routes need the token there like every other route. So the body is
 * read as it arrives and parsed here: "id:", "event:" and "data:" lines, a blank line ends an
 * event, a line starting with ':' is a heartbeat.
 *
 * FoamLive.watch(path, h) opens the stream and returns { close() }; h's callbacks:
 *   open()             the stream answers: every event from now on arrives, so this is when to
 *                      read what came before (the page sends no Last-Event-ID: a foamd on another
 *                      origin lets only Authorization and Content-Type through CORS, and a read
 *                      after open() covers the gap either way);
 *   event(type, data)  one event, its data decoded from JSON;
 *   down(err, final)   the stream failed or ended without "closed": the caller polls until
 *                      open() comes again; final (a 4xx answer such as 404) means no retry follows;
 *   done()             the stream ended after its "closed" event; no retry.
 * A failed stream is retried after RETRY_MS, doubling up to RETRY_MAX_MS.
 *
 * At most MAX_STREAMS streams are open at once: a browser keeps six connections to one HTTP/1.1
 * server, and the page's own requests need the others. A watch over the limit is "down" (its
 * caller polls) and retries like a failed one. */
'use strict';

const FoamLive = (() => {
  const MAX_STREAMS = 3, RETRY_MS = 500, RETRY_MAX_MS = 8000;
  let streams = 0;

  /* Read events from reader until the body ends; true if the last was "closed". */
  async function read(reader, h) {
    const dec = new TextDecoder();
    let buf = '', type = '', data = '', closed = false;
    for (;;) {
      const { value, done } = await reader.read();
      if (done) return closed;
      buf += dec.decode(value, { stream: true });
      let nl;
      while ((nl = buf.indexOf('\n')) >= 0) {
        const line = buf.charCodeAt(nl - 1) === 13 ? buf.slice(0, nl - 1) : buf.slice(0, nl);
        buf = buf.slice(nl + 1);
        if (line === '') {
          if (data !== '') {
            const t = type || 'message';
            let d = null;
            try { d = JSON.parse(data); } catch { d = data; }
            if (t === 'closed') closed = true;
            try { h.event(t, d); } catch (e) { console.error(e); } /* a page bug, not the stream's */
          }
          type = ''; data = '';
          continue;
        }
        if (line[0] === ':') continue;
        const c = line.indexOf(':');
        const name = c < 0 ? line : line.slice(0, c);
        let v = c < 0 ? '' : line.slice(c + 1);
        if (v[0] === ' ') v = v.slice(1);
        if (name === 'event') type = v;
        else if (name === 'data') data = data === '' ? v : data + '\n' + v;
      }
    }
  }

  function watch(path, h) {
    let ctl = null, closed = false, timer = 0, retry = RETRY_MS;

    function again(err) {
      h.down(err, false);
      if (!closed) timer = setTimeout(connect, retry);
      retry = Math.min(RETRY_MAX_MS, retry * 2);
    }

    async function connect() {
      if (closed) return;
      if (streams >= MAX_STREAMS) return again(new Error(`${MAX_STREAMS} event streams are open already`));
      streams++;
      ctl = new AbortController();
      let outcome;
      try {
        const resp = await fetch(FoamApi.base() + path, {
          headers: FoamApi.authHeaders({ Accept: 'text/event-stream' }), cache: 'no-store', signal: ctl.signal,
        });
        if (!resp.ok || !resp.body) {
          await resp.arrayBuffer().catch(() => {});
          const final = resp.status >= 400 && resp.status < 500 && resp.status !== 408 && resp.status !== 429;
          outcome = { err: new Error(`HTTP ${resp.status} from ${path}`), final };
        } else {
          retry = RETRY_MS;
          h.open();
          outcome = (await read(resp.body.getReader(), h)) ? { done: true } : { err: new Error('the stream ended') };
        }
      } catch (e) {
        outcome = { err: e };
      }
      streams--;
      if (closed) return;
      if (outcome.done) { closed = true; h.done(); } else if (outcome.final) { closed = true; h.down(outcome.err, true); } else again(outcome.err);
    }

    connect();
    return { close() { closed = true; clearTimeout(timer); if (ctl) ctl.abort(); } };
  }

  return { watch };
})();
