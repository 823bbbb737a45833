#!/usr/bin/env node
// run.js -- the typed-client test (ctest client-ts/tour): generate TypeScript types from
// api/openapi.yaml with openapi-typescript, type-check and compile tour.ts (tsc, strict) and
// type-check wrong.ts (each wrong use refused, see there), then run tour.js against a real foamd
// started on a free loopback port. The tools are those package-lock.json pins (npm ci).
// Usage: node tests/client-ts/run.js FOAMD OUTDIR [api/openapi.yaml]
'use strict';
const fs = require('fs');
const path = require('path');
const { spawn, execFileSync } = require('child_process');

const here = __dirname;
const root = path.join(here, '..', '..');
const [foamdArg, outArg, specArg = path.join(root, 'api', 'openapi.yaml')] = process.argv.slice(2);
if (!foamdArg || !outArg) {
  console.error('usage: run.js FOAMD OUTDIR [openapi.yaml]');
  process.exit(2);
}
// the tools run in OUTDIR: every path absolute
const [foamd, out, spec] = [foamdArg, outArg, specArg].map((p) => path.resolve(p));
const modules = path.join(root, 'node_modules');
fs.mkdirSync(out, { recursive: true });
for (const f of ['tour.ts', 'wrong.ts', 'tsconfig.json', 'tsconfig.wrong.json']) fs.copyFileSync(path.join(here, f), path.join(out, f));
// tour.js requires openapi-fetch from wherever the build directory is
const link = path.join(out, 'node_modules');
if (!fs.existsSync(link)) fs.symlinkSync(modules, link, 'dir');

function tool(what, args) {
  console.log(`== ${what}`);
  execFileSync(process.execPath, args, { cwd: out, stdio: 'inherit' });
}
tool('openapi-typescript: types from ' + path.relative(root, spec), [
  path.join(modules, 'openapi-typescript', 'bin', 'cli.js'),
  spec,
  '--redocly',
  path.join(here, 'redocly.yaml'),
  '-o',
  path.join(out, 'api.d.ts'),
]);
const tsc = path.join(modules, 'typescript', 'bin', 'tsc');
tool('tsc: tour.ts', [tsc, '-p', 'tsconfig.json']);
tool('tsc --noEmit: wrong.ts (every @ts-expect-error must be an error)', [tsc, '-p', 'tsconfig.wrong.json']);

console.log('== tour.js against a real foamd');
let stopping = false;
const d = spawn(foamd, ['--port', '0', '--quiet'], { stdio: ['ignore', 'pipe', 'inherit'] });
let text = '';
const timer = setTimeout(() => {
  console.error('foamd did not say where it listens within 20 s');
  stopping = true;
  d.kill('SIGTERM');
  process.exit(1);
}, 20000);
d.stdout.on('data', (b) => {
  text += b;
  const m = /listening on (http:\/\/\S+)/.exec(text);
  if (!m) return;
  clearTimeout(timer);
  d.stdout.removeAllListeners('data');
  d.stdout.resume();
  const t = spawn(process.execPath, [path.join(out, 'tour.js'), m[1]], { stdio: 'inherit' });
  t.on('exit', (code) => {
    stopping = true;
    d.kill('SIGTERM');
    process.exitCode = code === 0 ? 0 : 1;
  });
});
d.on('exit', (code, sig) => {
  if (!stopping || (code !== 0 && sig !== 'SIGTERM')) {
    console.error(`foamd exited (${code}, ${sig})`);
    process.exitCode = 1;
  }
});
