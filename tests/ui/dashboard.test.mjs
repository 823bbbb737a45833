// dashboard.test.mjs -- the dashboard in a real browser: Debian's headless chromium driven by
// playwright-core, against real foamd daemons on free ports (--port 0).
//
// Checks: the page loads with no console error and no failed request; a mean-field session is
// created from the form, stepped, and its fractions plot gains points while the step runs, from
// the session's event stream (no series polling while it runs); the exports (CSV, SVG, PNG) hold
// the data; bad input to create and to step shows the server's own problem detail next to the
// control; a network snapshot shows; a kinetic overlay is drawn, and its kinetic session is
// deleted when it is switched off, when another session is shown and when the page is left; an
// ensemble shows its SE bands (fractions and distribution), follows its stream and is
// cancelled from the page; a --tokens server refuses without the token and works with it
// (event streams included); another foamd works through --cors-origin (and one without it is
// reported as unreachable). Screenshots go to $ARTIFACTS and are checked to be non-blank.
//
// Environment: FOAMD (the binary), ARTIFACTS (a directory), CHROMIUM (default /usr/bin/chromium),
// FOAM_REQUIRE_BROWSER=1 turns "no browser" from a skip (exit 77) into a failure.
import { spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, writeFileSync, existsSync, chmodSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const FOAMD = process.env.FOAMD || join(here, '../../build/foamd');
const ARTIFACTS = process.env.ARTIFACTS || join(here, '../../build/ui-artifacts');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

function skip(why) {
  const must = process.env.FOAM_REQUIRE_BROWSER === '1';
  console.log(`${must ? 'FAILED' : 'SKIPPED'}: browser test not run: ${why}` +
              (must ? '' : ' (install with scripts/install-test-deps)'));
  process.exit(must ? 1 : 77);
}

if (!existsSync(CHROMIUM)) skip(`no browser at ${CHROMIUM} (apt-get install chromium)`);
let chromium;
try {
  ({ chromium } = await import(join(here, 'node_modules/playwright-core/index.mjs')));
} catch (e) {
  skip(`playwright-core is not installed in ${here} (npm ci there)`);
}

let failures = 0, checks = 0;
function check(cond, what) {
  checks++;
  if (!cond) { failures++; console.log(`CHECK failed: ${what}`); }
  else console.log(`ok: ${what}`);
}

/* ---- daemons ---- */

const daemons = [];
function startDaemon(args = []) {
  return new Promise((resolve, reject) => {
    const p = spawn(FOAMD, ['--port', '0', '--quiet', ...args], { stdio: ['ignore', 'pipe', 'inherit'] });
    daemons.push(p);
    let out = '';
    p.stdout.on('data', d => {
      out += d;
      const m = /listening on (http:\/\/\S+)/.exec(out);
      if (m) resolve({ url: m[1], proc: p });
    });
    p.on('exit', code => reject(new Error(`foamd ${args.join(' ')} exited with ${code}`)));
  });
}

function stopDaemons() {
  return Promise.all(daemons.map(p => new Promise(res => {
    if (p.exitCode !== null) return res(p.exitCode);
    p.removeAllListeners('exit');
    p.on('exit', code => res(code));
    p.kill('SIGTERM');
  })));
}

/* ---- page helpers ---- */

/* Console errors, page errors, failed requests and HTTP errors seen by a page. */
function watch(page) {
  const seen = [];
  page.on('console', m => { if (m.type() === 'error') seen.push('console: ' + m.text()); });
  page.on('pageerror', e => seen.push('page error: ' + e.message));
  page.on('requestfailed', r => {
    const why = r.failure() && r.failure().errorText;
    /* an event stream the page closes on purpose (another session shown) ends as aborted */
    if (/\/events$/.test(new URL(r.url()).pathname) && why === 'net::ERR_ABORTED') return;
    seen.push(`request failed: ${r.method()} ${r.url()} ${why}`);
  });
  page.on('response', r => { if (r.status() >= 400) seen.push(`HTTP ${r.status()} ${r.url()}`); });
  return seen;
}

/* A screenshot written to ARTIFACTS and checked in the browser: decoded on a canvas, it must have
 * many colours and no colour covering more than 98% of it. */
async function screenshot(page, name, target) {
  const png = await (target || page).screenshot(target ? {} : { fullPage: true });
  writeFileSync(join(ARTIFACTS, name), png);
  const stats = await page.evaluate(async b64 => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4) {
      const k = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
      counts.set(k, (counts.get(k) || 0) + 1);
    }
    return { colours: counts.size, top: Math.max(...counts.values()) / (d.length / 4), w: c.width, h: c.height };
  }, png.toString('base64'));
  check(stats.colours >= 16 && stats.top < 0.98,
        `screenshot ${name} (${stats.w}x${stats.h}) is not blank: ${stats.colours} colours, largest ${(stats.top * 100).toFixed(1)}%`);
}

async function connect(page, server, token) {
  await page.fill('#server', server || '');
  await page.fill('#token', token || '');
  await page.click('#connect-btn');
}

async function createSession(page, fields) {
  await page.selectOption('#f-model', fields.model);
  for (const [k, v] of Object.entries(fields)) {
    if (k === 'model') continue;
    const sel = `#f-${k}`;
    const tag = await page.$eval(sel, e => e.tagName + ':' + e.type);
    if (tag.startsWith('SELECT')) await page.selectOption(sel, String(v));
    else if (tag.endsWith('checkbox')) await page.setChecked(sel, !!v);
    else await page.fill(sel, String(v));
  }
  const before = await page.textContent('#s-title').catch(() => '');
  await page.click('#create-btn');
  await page.waitForFunction(prev => {
    const t = document.getElementById('s-title').textContent;
    return t && t !== prev && !document.getElementById('session').hidden;
  }, before);
  return (await page.textContent('#s-title')).split(':')[0];
}

async function download(page, button) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  const path = join(ARTIFACTS, d.suggestedFilename());
  await d.saveAs(path);
  return readFileSync(path);
}

/* The ids of the kinetic sessions on the server at url (the overlays: the main test creates
 * no other kinetic session there). */
async function kineticSessions(url) {
  const l = await (await fetch(url + '/v1/sessions')).json();
  return l.sessions.filter(s => s.model === 'kinetic').map(s => s.id);
}

/* Wait until the server at url has no kinetic session (the page deletes overlays without
 * waiting for the answer); false if one is still there after `ms`. */
async function noKinetic(url, ms = 20000) {
  for (const t0 = Date.now(); Date.now() - t0 < ms;) {
    if (!(await kineticSessions(url)).length) return true;
    await new Promise(r => setTimeout(r, 100));
  }
  return false;
}

/* Every request the page makes, with whether a step was running (the run button disabled). */
function logRequests(page) {
  const log = [];
  page.on('request', r => log.push({ method: r.method(), path: new URL(r.url()).pathname, at: Date.now() }));
  return log;
}

/* ---- the tests ---- */

/* Sessions with a server-side series (record every 0.01): the same run as the fallback's in one
 * request; a long run whose plot grows while it runs, then cancelled; an ensemble's band. */
async function testSeries(page, fallbackF3) {
  await page.fill('#r-every', '0.01');
  const sid = await createSession(page, { model: 'meanfield', preset: 'hex', cells: 200000, seed: 7 });
  await page.waitForSelector('#points-box', { state: 'hidden', timeout: 10000 }).catch(() => {});
  check(await page.isHidden('#points-box'), 'a recording session steps in one request (no "points" field)');
  await page.fill('#target', '0.9');
  await page.click('#run-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled, null, { timeout: 300000 });
  check(Number(await page.getAttribute('#plot-fractions', 'data-points')) === 6 * 91,
        'the series plot ends with 91 points (every 0.01 up to 0.9) of 6 curves');
  const csv = (await download(page, '#fractions-csv')).toString().trim().split('\n');
  const head = csv[0].split(','), last = csv[csv.length - 1].split(',').map(Number);
  check(csv.length === 92 && last[head.indexOf('f3')] === fallbackF3,
        `the series at t = 0.9 equals the 40-piece run (f3 ${last[head.indexOf('f3')]} and ${fallbackF3})`);
  check(/series \(recorded by the server\)/.test(await page.textContent('#plot-note')), 'the plot says its points are the server\'s series');

  /* a long step: the plot grows while it runs; cancel stops it */
  const sent = logRequests(page);
  const big = await createSession(page, { model: 'meanfield', preset: 'hex', cells: 1000000000, seed: 1 });
  console.log(`long session ${big}, series session ${sid}`);
  await page.fill('#target', '0.9');
  const atRun = sent.length;
  await page.click('#run-btn');
  await page.waitForFunction(() => Number(document.getElementById('plot-fractions').dataset.points) >= 6 * 3, null, { timeout: 300000 });
  const n1 = Number(await page.getAttribute('#plot-fractions', 'data-points'));
  await page.waitForFunction(n => Number(document.getElementById('plot-fractions').dataset.points) >= n + 6 * 3, n1, { timeout: 300000 });
  const n2 = Number(await page.getAttribute('#plot-fractions', 'data-points'));
  const running = await page.isDisabled('#run-btn');
  const bar = Number(await page.getAttribute('#progress', 'value'));
  check(running && bar > 0 && bar < 1, `the series plot gains points while the step runs (${n1} -> ${n2}, progress ${bar.toFixed(3)})`);
  const seriesReads = sent.slice(atRun).filter(r => r.path === `/v1/sessions/${big}/series`).length;
  const polls = sent.slice(atRun).filter(r => r.path === `/v1/sessions/${big}` && r.method === 'GET').length;
  const streams = sent.filter(r => r.path === `/v1/sessions/${big}/events`).length;
  check(streams >= 1 && seriesReads === 0 && polls <= 1,
        `the points come from the event stream: ${streams} stream, ${seriesReads} series reads and ${polls} session reads while ${(n2 - n1) / 6} points arrived`);
  check(/running, \d+ ruptures done/.test(await page.textContent('#s-state')) && !/polled/.test(await page.textContent('#s-state')),
        `the step's progress comes from the stream ("${await page.textContent('#s-state')}")`);
  await page.click('#cancel-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled, null, { timeout: 60000 });
  const s = await (await fetch(`${page.url().replace(/\/$/, '')}/v1/sessions/${big}`)).json();
  check(s.operation && s.operation.stop === 'cancelled' && s.time < 0.9, `cancel stopped the step (stop ${s.operation && s.operation.stop}, t = ${s.time})`);
  await page.click(`#sessions tr[data-id="${big}"] button:nth-of-type(2)`);
  await page.waitForFunction(i => !document.querySelector(`#sessions tr[data-id="${i}"]`), big);
  check(true, 'delete removes the session from the list');

  /* an ensemble: mean with an SE band and the single paths */
  await page.selectOption('#f-model', 'meanfield');
  await page.fill('#f-cells', '2000');
  await page.click('#ens-box summary');
  await page.fill('#e-replicas', '20');
  await page.fill('#e-every', '0.01');
  await page.click('#ens-btn');
  await page.waitForFunction(() => /mean of 20 replicas/.test(document.getElementById('plot-note').textContent), null, { timeout: 300000 });
  const bands = await page.$$eval('#plot-fractions path[fill-opacity]', ps => ps.length);
  check(bands === 6, `an ensemble's fractions plot has 6 SE bands (${bands})`);
  const dbands = await page.$$eval('#plot-distribution path[fill-opacity]', ps => ps.length);
  const dcurves = await page.$$eval('#plot-distribution path:not([fill-opacity])', ps => ps.length);
  check(dbands === 4 && dcurves === 4, `its distribution over n: 4 chosen times, each with its SE band (${dcurves} curves, ${dbands} bands)`);
  const dcsv = (await download(page, '#distribution-csv')).toString().trim().split('\n');
  check(/^n(,t=[0-9.]+,t=[0-9.]+_se){4}$/.test(dcsv[0]), `the ensemble's distribution CSV has the SE (${dcsv[0]})`);
  await page.check('#show-paths');
  const faint = await page.$$eval('#plot-fractions path[stroke-opacity="0.18"]', ps => ps.map(p => (p.getAttribute('d').match(/M/g) || []).length));
  check(faint.length === 6 && faint.every(n => n === 20), `the single paths: 6 curves of 20 replicas (${faint.join(' ')})`);
  const ecsv = (await download(page, '#fractions-csv')).toString().trim().split('\n');
  check(ecsv[0].startsWith('t,') && ecsv[0].includes('p3,p3_se') && ecsv.length === 92, `the ensemble CSV: mean and SE at 91 times (${ecsv.length - 1} rows)`);
  await screenshot(page, 'ensemble-plot.png', await page.$('#plot-fractions'));

  /* a long ensemble: its progress from its stream, then cancelled from the page */
  await page.fill('#f-cells', '1000000000');
  await page.fill('#e-replicas', '4');
  const esent = logRequests(page);
  await page.click('#ens-btn');
  await page.waitForFunction(() => /^e\S*: ensemble of 4 /.test(document.getElementById('s-title').textContent));
  const eid = (await page.textContent('#s-title')).split(':')[0];
  await page.waitForFunction(() => /running \d+%/.test(document.getElementById('s-state').textContent), null, { timeout: 120000 });
  check(esent.some(r => r.path === `/v1/ensembles/${eid}/events`), `the ensemble ${eid} is followed by its event stream`);
  await page.click('#ens-cancel-btn');
  await page.waitForFunction(() => /; cancelled/.test(document.getElementById('s-state').textContent), null, { timeout: 60000 });
  const ens = await (await fetch(`${page.url().replace(/\/$/, '')}/v1/ensembles/${eid}`)).json();
  check(ens.state === 'cancelled' && ens.replicas_done < 4, `the cancel button cancelled the ensemble (state ${ens.state}, ${ens.replicas_done} of 4 replicas)`);
  /* the state line and the button are redrawn by separate updates: wait (bounded) for the button */
  const cancelOff = await page.waitForFunction(() => document.getElementById('ens-cancel-btn').disabled, null, { timeout: 10000 })
    .then(() => true, () => false);
  check(cancelOff, 'cancel is disabled once the ensemble has ended');
  await page.fill('#f-cells', '2000');
  await page.click('#ens-box summary');
  await page.click(`#sessions tr[data-id="${sid}"] button`);
  await page.waitForFunction(i => document.getElementById('s-title').textContent.startsWith(i), sid);
  return sid;
}

/* whether the daemon under test has ensembles (the ensemble branch's POST /v1/ensembles) */
let ensembleApi = false;

async function testMain(browser, A) {
  ensembleApi = (await fetch(A.url + '/v1/ensembles')).status !== 404;
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const seen = watch(page);
  const t0 = Date.now();
  await page.goto(A.url + '/');
  await page.waitForSelector('#work', { state: 'visible' });
  check((await page.textContent('#conn-state')).includes(A.url), 'the page connects to its own server');
  console.log(`page ready in ${Date.now() - t0} ms`);

  /* the fallback (no series): a mean-field session stepped to t = 0.9 in 40 pieces, every
   * redraw's point count logged */
  if (ensembleApi) await page.fill('#r-every', '');
  const id = await createSession(page, { model: 'meanfield', preset: 'hex', cells: 200000, seed: 7 });
  check(/^s[0-9a-f]+$/.test(id), `created session ${id}`);
  await page.evaluate(() => {
    window.__points = [];
    const svg = document.getElementById('plot-fractions');
    new MutationObserver(() => window.__points.push({
      n: Number(svg.dataset.points), running: document.getElementById('run-btn').disabled,
    })).observe(svg, { attributes: true, attributeFilter: ['data-points'] });
  });
  await page.fill('#target', '0.9');
  await page.fill('#points', '40');
  await page.click('#run-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled, null, { timeout: 300000 });
  const log = await page.evaluate(() => window.__points);
  const during = log.filter(x => x.running).map(x => x.n);
  const rising = during.every((n, i) => i === 0 || n >= during[i - 1]) && during[during.length - 1] > during[0];
  check(during.length >= 20 && rising, `the fractions plot gains points while the step runs (${during.join(' ')})`);
  check(Number(await page.getAttribute('#plot-fractions', 'data-points')) === 6 * 41,
        'the fractions plot ends with 41 points of 6 curves');
  check((await page.$$('#plot-fractions path')).length >= 6, 'the fractions plot has its 6 curves');

  const csv = (await download(page, '#fractions-csv')).toString().trim().split('\n');
  const head = csv[0].split(','), last = csv[csv.length - 1].split(',').map(Number);
  const col = name => last[head.indexOf(name)];
  check(csv.length === 42 && Math.abs(col('t') - 0.9) < 1e-9, `fractions CSV: 41 rows up to t = 0.9 (${csv.length - 1} rows)`);
  check(col('f3') > 0.6 && col('f3') < 1, `at t = 0.9 most cells are 3-gons (f3 = ${col('f3')}; the paper's figure 9)`);
  const svg = (await download(page, '#fractions-svg')).toString();
  check(svg.startsWith('<?xml') && svg.includes('<svg') && (svg.match(/<path/g) || []).length >= 6, 'fractions SVG export');
  const png = await download(page, '#gel-png');
  check(png.length > 2000 && png.subarray(1, 4).toString() === 'PNG', `gel PNG export (${png.length} bytes)`);
  const gel = (await download(page, '#gel-csv')).toString().trim().split('\n');
  check(gel[0] === 't,ruptures,gel_fraction' && gel.length === 42, 'gel CSV export');

  const fallbackF3 = col('f3');
  let sid = id;
  if (ensembleApi) sid = await testSeries(page, fallbackF3);

  await page.check('#dist-log');
  await page.fill('#dist-times', '0, 0.45, 0.9');
  await page.press('#dist-times', 'Enter');
  await page.dispatchEvent('#dist-times', 'change');
  const dist = (await download(page, '#distribution-csv')).toString().trim().split('\n');
  check(dist[0] === 'n,t=0,t=0.45,t=0.9', `distribution CSV at the chosen times (${dist[0]})`);

  await page.click('#overlay-btn');
  await page.waitForFunction(() => document.querySelectorAll('#plot-fractions path[stroke-dasharray]').length >= 6,
                             null, { timeout: 300000 });
  check(true, 'the kinetic overlay draws its 6 dashed curves');
  await page.waitForSelector('#overlay-btn[data-state="on"]', { timeout: 300000 });
  const ov = (await download(page, '#fractions-csv')).toString().trim().split('\n');
  const oh = ov[0].split(','), ol = ov[ov.length - 1].split(',').map(Number);
  const kf3 = ol[oh.indexOf('kinetic_f3')], f3 = ol[oh.indexOf('f3')];
  check(Math.abs(kf3 - f3) < 0.03, `kinetic overlay at t = 0.9: f3 ${kf3} against the chain's ${f3} (the paper's figure 9)`);
  const og = (await download(page, '#gel-csv')).toString().trim().split('\n');
  const kgel = Number(og[og.length - 1].split(',')[3]);
  check(og[0].endsWith(',kinetic_gel_fraction') && kgel > 0.2, `kinetic gel fraction at t = 0.9 in the gel CSV (${kgel})`);
  await screenshot(page, 'fractions-plot.png', await page.$('#plot-fractions'));
  const kin = await kineticSessions(A.url);
  check(kin.length === 1, `the overlay is one kinetic session on the server (${kin.join(' ')})`);
  await page.click('#overlay-btn');
  await page.waitForSelector('#overlay-btn[data-state="off"]');
  check(await noKinetic(A.url), 'switching the overlay off deletes its kinetic session');
  check(await page.$$eval('#plot-fractions path[stroke-dasharray]', ps => ps.length) === 0, 'and removes its dashed curves');
  await page.click('#overlay-btn'); /* on again: showing another session must delete it */
  await page.waitForSelector('#overlay-btn[data-state="on"]', { timeout: 300000 });
  check((await kineticSessions(A.url)).length === 1, 'the overlay switched on again');

  /* a network session with geometry shows its snapshot */
  await createSession(page, { model: 'network', preset: 'voronoi', cells: 400, seed: 3, geometry: true });
  check(await noKinetic(A.url), 'showing another session deletes the overlay\'s kinetic session');
  await page.waitForFunction(() => { const i = document.getElementById('snap-img'); return !i.hidden && i.complete && i.naturalWidth > 0; });
  await page.click('#mode-ruptures');
  await page.fill('#target', '150');
  /* the pieces field is read at run time and shown only for a session without a series; the
     page may hide it while this runs, so set it without waiting for it to be visible */
  await page.$eval('#points', el => { el.value = '5'; });
  await page.click('#run-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled);
  await page.click('#snap-btn');
  await page.waitForFunction(() => { const i = document.getElementById('snap-img'); return i.complete && i.naturalWidth > 0; });
  const snapSvg = (await download(page, '#snap-dl')).toString();
  check(/150 ruptures/.test(snapSvg), 'the refreshed network snapshot shows 150 ruptures');
  await screenshot(page, 'snapshot.png', await page.$('#snap-img'));

  check(seen.length === 0, `no console error or failed request (${seen.join('; ') || 'none'})`);

  /* bad input: the server's problem detail, next to the control that caused it */
  const curl = await fetch(A.url + '/v1/sessions', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: '{"model":"meanfield","preset":"hex","cells":-5}' });
  const problem = await curl.json();
  await page.selectOption('#f-model', 'meanfield');
  await page.fill('#f-cells', '-5');
  await page.click('#create-btn');
  await page.waitForSelector('.err[data-for="cells"]:not([hidden])');
  const msg = await page.textContent('.err[data-for="cells"]');
  check(msg.includes(problem.detail) && msg.includes('422'), `bad cells: "${msg}" next to the cells field`);
  check(await page.getAttribute('#f-cells', 'aria-invalid') === 'true', 'the cells field is marked invalid');
  /* and for a step: a negative time, next to the target field */
  await page.click('#mode-time');
  await page.fill('#target', '-1');
  await page.click('#run-btn');
  await page.waitForSelector('.err[data-for="until_time"]:not([hidden])');
  const smsg = await page.textContent('.err[data-for="until_time"]');
  check(smsg.includes("'until_time' must be in") && smsg.includes('422'), `bad step target: "${smsg}" next to the target field`);
  check(await page.getAttribute('#target', 'aria-invalid') === 'true', 'the target field is marked invalid');
  await page.fill('#target', '0.9');

  await page.fill('#f-cells', '1000');
  await page.fill('#f-histogram', '2:5');
  await page.selectOption('#f-preset', 'custom');
  await page.click('#create-btn');
  await page.waitForSelector('.err[data-for="histogram"]:not([hidden])');
  check((await page.textContent('.err[data-for="histogram"]')).includes('side number 2 is outside'),
        'a bad histogram option is reported next to its field');
  const afterBadInput = seen.length; /* the 422s above were asked for */

  /* a server without ensembles says so when the panel is opened (and asks only then) */
  if (!ensembleApi) {
    await page.click('#ens-box summary');
    await page.waitForSelector('#ens-list-err:not([hidden])');
    check((await page.textContent('#ens-list-err')).includes('no ensembles API'), 'the ensembles panel says this server has none');
    await page.click('#ens-box summary');
  }

  /* the whole page (docs/dashboard.png), and at phone width */
  await page.fill('#f-histogram', '');
  await page.selectOption('#f-preset', 'hex');
  await page.click(`#sessions tr[data-id="${sid}"] button`);
  await page.waitForFunction(i => document.getElementById('s-title').textContent.startsWith(i), sid);
  await page.fill('#dist-times', '');
  await page.dispatchEvent('#dist-times', 'change');
  await page.click('#overlay-btn');
  await page.waitForSelector('#overlay-btn[data-state="on"]', { timeout: 300000 });
  await page.evaluate(() => { document.activeElement.blur(); document.querySelector('.scroll').scrollLeft = 0; });
  await screenshot(page, 'dashboard.png');
  await page.setViewportSize({ width: 390, height: 844 });
  const wide = await page.evaluate(() => document.documentElement.scrollWidth);
  check(wide <= 400, `no sideways scrolling at phone width (page ${wide} px wide)`);
  await screenshot(page, 'dashboard-phone.png');

  /* keyboard: Tab reaches the run button and Enter on it starts a step */
  await page.setViewportSize({ width: 1280, height: 900 });
  let reached = false;
  for (let i = 0; i < 80 && !reached; i++) {
    await page.keyboard.press('Tab');
    reached = await page.evaluate(() => document.activeElement && document.activeElement.id === 'run-btn');
  }
  check(reached, 'the run button is reachable with Tab');
  check((await kineticSessions(A.url)).length === 1, 'the overlay is on before the page is left');
  const late = seen.slice(afterBadInput);
  check(late.length === 0, `no console error or failed request after the bad input either (${late.join('; ') || 'none'})`);
  await page.goto('about:blank'); /* its keepalive DELETE is reported as aborted: the page is gone */
  check(await noKinetic(A.url), 'leaving the page deletes the overlay\'s kinetic session');
  await page.close();
}

/* Event streams refused (every .../events request aborted): the page polls, its plot still
 * grows while a step runs, and once streams are let through again it reconnects. */
async function testPolling(browser, A) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  let blocked = true;
  await page.route(/\/events$/, route => blocked ? route.abort('connectionrefused') : route.continue());
  await page.goto(A.url + '/');
  await page.waitForSelector('#work', { state: 'visible' });
  const id = await createSession(page, { model: 'meanfield', preset: 'hex', cells: 1000000000, seed: 2 });
  const sent = logRequests(page);
  await page.fill('#target', '0.9');
  await page.click('#run-btn');
  await page.waitForFunction(() => Number(document.getElementById('plot-fractions').dataset.points) >= 6 * 3, null, { timeout: 300000 });
  const n1 = Number(await page.getAttribute('#plot-fractions', 'data-points'));
  await page.waitForFunction(n => Number(document.getElementById('plot-fractions').dataset.points) >= n + 6 * 2, n1, { timeout: 300000 });
  const reads = sent.filter(r => r.path === `/v1/sessions/${id}/series`).length;
  check(/polled: no event stream/.test(await page.textContent('#s-state')) && reads >= 2,
        `without event streams the page polls (${reads} series reads) and the plot still grows from ${n1 / 6} points`);
  blocked = false;
  const back = await page.waitForResponse(r => r.url().endsWith(`/v1/sessions/${id}/events`) && r.status() === 200, { timeout: 30000 });
  check(!!back, 'once streams are let through the page reconnects');
  await page.waitForFunction(() => !/polled/.test(document.getElementById('s-state').textContent), null, { timeout: 30000 });
  check(true, 'and its progress comes from the stream again');
  await page.click('#cancel-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled, null, { timeout: 60000 });
  await fetch(`${A.url}/v1/sessions/${id}`, { method: 'DELETE' });
  await page.close();
}

async function testTokens(browser, tokensFile) {
  const T = await startDaemon(['--tokens', tokensFile]);
  const page = await browser.newPage();
  await page.goto(T.url + '/');
  await page.waitForSelector('.err[data-for="token"]:not([hidden])');
  const msg = await page.textContent('.err[data-for="token"]');
  check(/token is required/.test(msg) && /401/.test(msg), `without the token: "${msg}" next to the token field`);
  check(await page.isHidden('#work'), 'nothing is shown without the token');
  await connect(page, '', 'wrong-token');
  await page.waitForFunction(() => /not valid/.test(document.querySelector('.err[data-for="token"]').textContent));
  check(true, 'a wrong token is refused');
  await connect(page, '', 'tok-ui-test');
  await page.waitForSelector('#work', { state: 'visible' });
  const stream = page.waitForResponse(r => /\/v1\/sessions\/[^/]+\/events$/.test(r.url()));
  const id = await createSession(page, { model: 'meanfield', preset: 'hex', cells: 1000 });
  check((await stream).status() === 200, 'the session\'s event stream opens with the token (sent as an Authorization header)');
  const r = await fetch(`${T.url}/v1/sessions/${id}`, { headers: { Authorization: 'Bearer tok-ui-test' } });
  check(r.status === 200, `with the token the page creates a session (${id})`);
  const stored = await page.evaluate(() => [sessionStorage.getItem('foamd.token'), localStorage.length]);
  check(stored[0] === 'tok-ui-test' && stored[1] === 0, 'the token is in sessionStorage and nothing in localStorage');
  await page.close();
}

async function testCors(browser, A, tokensFile) {
  const origin = new URL(A.url).origin;
  const C = await startDaemon(['--cors-origin', origin, '--tokens', tokensFile]);
  const N = await startDaemon([]); /* no --cors-origin */
  const page = await browser.newPage();
  await page.goto(A.url + '/');
  await page.waitForSelector('#work', { state: 'visible' });
  await connect(page, C.url, 'tok-ui-test');
  await page.waitForFunction(u => document.getElementById('conn-state').textContent.includes(u), C.url);
  const id = await createSession(page, { model: 'kinetic', preset: 'hex', cells: 5000 });
  await page.fill('#target', '0.5');
  /* the pieces field is read at run time and shown only for a session without a series; the
     page may hide it while this runs, so set it without waiting for it to be visible */
  await page.$eval('#points', el => { el.value = '5'; });
  await page.click('#run-btn');
  await page.waitForFunction(() => !document.getElementById('run-btn').disabled);
  const r = await fetch(`${C.url}/v1/sessions/${id}`, { headers: { Authorization: 'Bearer tok-ui-test' } });
  const s = await r.json();
  check(r.status === 200 && Math.abs(s.time - 0.5) < 1e-9, `a second origin (${C.url}) works through CORS, with a token`);
  const want = ensembleApi ? 51 : 6; /* its series every 0.01, or the 5 pieces and the start */
  check(await page.getAttribute('#plot-fractions', 'data-points') === String(6 * want), `its plot has the ${want} points`);
  await connect(page, N.url, '');
  await page.waitForSelector('.err[data-for="server"]:not([hidden])');
  const msg = await page.textContent('.err[data-for="server"]');
  check(msg.includes('--cors-origin ' + origin), `a foamd without --cors-origin: "${msg}"`);
  await page.evaluate(() => sessionStorage.clear());
  await page.close();
}

mkdirSync(ARTIFACTS, { recursive: true });
const dir = mkdtempSync(join(tmpdir(), 'foamd-ui-'));
const tokensFile = join(dir, 'tokens');
writeFileSync(tokensFile, 'tok-ui-test alice\n');
chmodSync(tokensFile, 0o600);

let browser;
try {
  const A = await startDaemon([]);
  browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--disable-dev-shm-usage'] });
  await testMain(browser, A);
  if (ensembleApi) await testPolling(browser, A);
  await testTokens(browser, tokensFile);
  await testCors(browser, A, tokensFile);
} catch (e) {
  failures++;
  console.log('FAILED: ' + (e.stack || e));
  /* what the page showed: its messages and a picture */
  for (const ctx of browser ? browser.contexts() : [])
    for (const p of ctx.pages()) {
      const msgs = await p.$$eval('.err:not([hidden]), #s-state, #plot-note, #conn-state', es => es.map(x => x.id + ': ' + x.textContent)).catch(() => []);
      console.log('page ' + p.url() + ' shows: ' + msgs.join(' | '));
      await p.screenshot({ path: join(ARTIFACTS, 'failure.png'), fullPage: true }).catch(() => {});
    }
} finally {
  if (browser) await browser.close();
  const codes = await stopDaemons();
  check(codes.every(c => c === 0), `every foamd exited cleanly (${codes.join(' ')})`);
}
console.log(`${checks} checks, ${failures} failed; screenshots in ${ARTIFACTS}`);
process.exit(failures ? 1 : 0);
