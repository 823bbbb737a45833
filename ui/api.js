/* api.js -- the dashboard's connection to a foamd: which server, which token, one request call.
 *
 * The server is the one the page came from unless the user names another (that foamd must be
 * started with --cors-origin set to this page's origin). The token, for --tokens servers, lives
 * in this tab's sessionStorage only: it is gone when the tab closes and never reaches disk.
 *
 * FoamApi.request(method, path, body) resolves to the decoded answer (JSON, or text for SVG)
 * and rejects with an ApiError: for a problem+json answer its status, type, title and detail,
 * and `field`, the first quoted name in the detail ("'cells' must be ...") so the page can show
 * the message next to the control that caused it. */
'use strict';

const FoamApi = (() => {
  const store = window.sessionStorage;

  class ApiError extends Error {
    constructor(status, problem) {
      super(problem.detail || problem.title || ('HTTP ' + status));
      this.status = status;
      this.type = problem.type || '';
      this.title = problem.title || '';
      this.detail = problem.detail || this.message;
      const m = /'([A-Za-z_][A-Za-z0-9_]*)'/.exec(this.detail);
      this.field = m ? m[1] : '';
    }
  }

  function base() {
    return (store.getItem('foamd.server') || window.location.origin).replace(/\/+$/, '');
  }

  function setServer(url) {
    url = url.trim();
    if (!url || url.replace(/\/+$/, '') === window.location.origin) store.removeItem('foamd.server');
    else store.setItem('foamd.server', url);
  }

  function token() { return store.getItem('foamd.token') || ''; }

  function setToken(t) {
    t = t.trim();
    if (t) store.setItem('foamd.token', t);
    else store.removeItem('foamd.token');
  }

  /* The headers every call carries: the token, when there is one. */
  function authHeaders(more) {
    const h = Object.assign({}, more);
    if (token()) h.Authorization = 'Bearer ' + token();
    return h;
  }

  async function request(method, path, body) {
    const headers = authHeaders();
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    let resp;
    try {
      resp = await fetch(base() + path, {
        method, headers, body: body === undefined ? undefined : JSON.stringify(body),
        cache: 'no-store',
      });
    } catch {
      throw new ApiError(0, {
        title: 'unreachable',
        detail: `cannot reach ${base()} (is it running? a foamd on another origin needs ` +
                `--cors-origin ${window.location.origin})`,
      });
    }
    const ctype = resp.headers.get('Content-Type') || '';
    if (!resp.ok) {
      let problem = { detail: `HTTP ${resp.status} from ${path}` };
      if (ctype.includes('json')) problem = await resp.json().catch(() => problem);
      throw new ApiError(resp.status, problem);
    }
    if (resp.status === 204) { await resp.arrayBuffer(); return null; } /* read to the end: an unread answer counts as aborted */
    if (ctype.includes('json')) return resp.json();
    return resp.text();
  }

  return { ApiError, base, setServer, token, setToken, authHeaders, request };
})();
