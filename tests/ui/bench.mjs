// bench.mjs -- the dashboard's speed figures, printed (not asserted): page size, first paint
// from a local foamd, and the redraw time of the fractions plot of a 50-replica ensemble
// (91 times, 6 curves, SE bands, with and without the 300 faint single paths).
//
// "to the next frame" waits for the browser's next 60 Hz frame, so it is about 16.7 ms whenever
// the redraw fits in one frame; "frames missed" counts the redraws after which the next frame
// came more than 1.5 frames later.
//
// Run: node tests/ui/bench.mjs   (FOAMD, CHROMIUM as for dashboard.test.mjs)
import { spawn } from 'node:child_process';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const FOAMD = process.env.FOAMD || join(here, '../../build/foamd');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const { chromium } = await import(join(here, 'node_modules/playwright-core/index.mjs'));

const daemon = spawn(FOAMD, ['--port', '0', '--quiet'], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise(res => {
  let out = '';
  daemon.stdout.on('data', d => { out += d; const m = /listening on (http:\/\/\S+)/.exec(out); if (m) res(m[1]); });
});
const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox', '--disable-dev-shm-usage'] });
const LOADS = 13; /* cold loads; the first only warms the browser */
const median = a => { const s = [...a].sort((x, y) => x - y); return s[Math.floor(s.length / 2)]; };

/* page size and first paint, each load in a fresh context (empty cache) */
const fcp = [], ready = [];
let bytes = 0, files = 0;
for (let i = 0; i < LOADS; i++) {
  const ctx = await browser.newContext();
  const page = await ctx.newPage();
  await page.goto(url + '/');
  await page.waitForSelector('#work', { state: 'visible' });
  const t = await page.evaluate(() => {
    const own = [performance.getEntriesByType('navigation')[0],
                 ...performance.getEntriesByType('resource').filter(e => e.name.includes('/ui/'))];
    return { fcp: performance.getEntriesByName('first-contentful-paint')[0].startTime,
             ready: performance.now(), bytes: own.reduce((s, e) => s + e.encodedBodySize, 0), files: own.length };
  });
  if (i > 0) { fcp.push(t.fcp); ready.push(t.ready); } /* the first load warms the browser */
  bytes = t.bytes; files = t.files;
  await ctx.close();
}
console.log(`page size: ${bytes} bytes in ${files} files (uncompressed)`);
console.log(`first contentful paint: median ${median(fcp).toFixed(0)} ms, max ${Math.max(...fcp).toFixed(0)} ms over ${fcp.length} cold loads`);
console.log(`connected (models and session list loaded): median ${median(ready).toFixed(0)} ms`);

/* redraw of a 50-replica, 91-point, 6-curve ensemble plot */
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
await page.goto(url + '/');
await page.waitForSelector('#work', { state: 'visible' });
const r = await page.evaluate(async () => {
  const R = 50, T = 91, NS = [3, 4, 5, 6, 7, 8];
  const COLORS = { 3: '#d73027', 4: '#f46d43', 5: '#b8860b', 6: '#1a9850', 7: '#4575b4', 8: '#313695' };
  const times = Array.from({ length: T }, (_, i) => i / 100);
  const paths = [];
  for (let k = 0; k < R; k++) {
    const p = { replica: k, seed: k, t: times };
    for (const n of NS) p['p' + n] = times.map(t => Math.max(0, Math.exp(-Math.pow(n - 6 + 3 * t, 2)) + 0.01 * Math.sin(k + n + 40 * t)));
    p.gel_fraction = times.map(t => t > 0.75 ? (t - 0.75) * 2 : 0);
    paths.push(p);
  }
  const mean = { t: times }, se = { t: times.map(() => null) };
  for (const key of [...NS.map(n => 'p' + n), 'gel_fraction']) {
    mean[key] = times.map((_, i) => paths.reduce((s, p) => s + p[key][i], 0) / R);
    se[key] = times.map((_, i) => Math.sqrt(paths.reduce((s, p) => s + Math.pow(p[key][i] - mean[key][i], 2), 0) / (R - 1) / R));
  }
  const result = { times, replicas: R, mean, se, paths };
  document.getElementById('session').hidden = false;
  const svg = document.getElementById('plot-fractions');
  const out = {};
  for (const withPaths of [false, true]) {
    const ms = [];
    for (let i = 0; i < 60; i++) {
      const t0 = performance.now();
      FoamChart.draw(svg, FoamEnsemblePlots.fractionsSpec(result, NS, COLORS, withPaths));
      svg.getBoundingClientRect(); /* style and layout included */
      await new Promise(res => requestAnimationFrame(() => res()));
      ms.push(performance.now() - t0);
    }
    const js = [];
    for (let i = 0; i < 60; i++) {
      const t0 = performance.now();
      FoamChart.draw(svg, FoamEnsemblePlots.fractionsSpec(result, NS, COLORS, withPaths));
      svg.getBoundingClientRect();
      js.push(performance.now() - t0);
    }
    ms.sort((a, b) => a - b); js.sort((a, b) => a - b);
    out[withPaths ? 'paths' : 'mean'] = { frame: ms[30], frameMax: ms[59], js: js[30], jsMax: js[59], points: svg.dataset.points,
                                           missed: ms.filter(x => x > 1.5 * 1000 / 60).length };
  }
  return out;
});
for (const [k, v] of Object.entries(r))
  console.log(`redraw, 50 replicas x 91 times x 6 curves, ${k === 'paths' ? 'mean + SE band + 300 single paths' : 'mean + SE band'} ` +
              `(${v.points} points): draw + layout median ${v.js.toFixed(2)} ms (max ${v.jsMax.toFixed(2)}), ` +
              `to the next frame median ${v.frame.toFixed(2)} ms (max ${v.frameMax.toFixed(2)}), frames missed ${v.missed} of 60`);
await browser.close();
daemon.kill('SIGTERM');
