/* main.js -- starts the dashboard: each part wires its controls, then the page connects.
 * The parts (loaded before this, in index.html's order): api.js (the server and the token),
 * dom.js, state.js, live.js (an event stream), follow.js (a session followed live),
 * connect.js, sessions.js (the list), create.js (the form), step.js (the session shown and its
 * steps), overlay.js (the kinetic overlay), snapshot.js, chart.js (drawing), ensemble-plots.js,
 * plots.js (the session's plots), ensemble-panel.js (the panel), export.js (CSV, SVG, PNG).
 * ui/embed.cmake serves them concatenated, as one script. */
'use strict';

FoamConnect.init();
FoamStep.init();
FoamOverlay.init();
FoamSnapshot.init();
FoamPlots.init();
FoamEnsemblePanel.init();
FoamExport.init();
for (const f of ['connect', 'create', 'ens-form']) FoamDom.clearOnInput(document.getElementById(f));
FoamCreate.init();
/* after the first frame: the page paints before its first API calls and their work */
requestAnimationFrame(() => setTimeout(FoamConnect.connect, 0));
