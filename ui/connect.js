/* connect.js -- connecting to a foamd: the server field (this page's own by default, another
 * through its --cors-origin) and the token; what the server offers is read once here (its
 * models, and whether it has /v1/ensembles and with them session series). */
'use strict';

const FoamConnect = (() => {
  const { $, say, clearErrors, showError } = FoamDom;
  const { state } = FoamState;

  async function connect() {
    const form = $('connect');
    clearErrors(form);
    FoamStep.close(); /* its stream and overlay are the old server's */
    FoamEnsemblePanel.leave();
    const before = FoamApi.base();
    FoamApi.setServer($('server').value);
    if (FoamApi.base() !== before) state.records.clear();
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
      FoamCreate.build();
      await FoamSessions.refresh();
      say('conn-state', `connected to ${FoamApi.base()}`);
      $('work').hidden = false;
      FoamSessions.start();
    } catch (e) {
      say('conn-state', 'not connected');
      $('work').hidden = true;
      FoamSessions.stop();
      if (e.status === 401) e.field = 'token';
      else if (e.status === 0) e.field = 'server';
      showError(form, e, 'conn-err');
    }
  }

  function init() {
    $('server').value = FoamApi.base() === window.location.origin ? '' : FoamApi.base();
    $('server').placeholder = window.location.origin;
    $('token').value = FoamApi.token();
    $('connect').addEventListener('submit', ev => { ev.preventDefault(); connect(); });
  }

  return { init, connect };
})();
