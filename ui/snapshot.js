/* snapshot.js -- the network snapshot of a network session created with "geometry"
 * (GET .../snapshot.svg, the cells coloured by number of sides), read on request. */
'use strict';

const FoamSnapshot = (() => {
  const { $, clearErrors, showError } = FoamDom;
  const { state } = FoamState;

  async function refresh() {
    const id = state.selected;
    clearErrors($('snap-box'));
    try {
      const svg = await FoamApi.request('GET', `/v1/sessions/${id}/snapshot.svg`);
      if (id !== state.selected) return;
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

  function init() { $('snap-btn').addEventListener('click', refresh); }

  return { init, refresh };
})();
