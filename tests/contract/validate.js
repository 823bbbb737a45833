#!/usr/bin/env node
// validate.js -- the contract test: every exchange the API tests logged (tests/api/daemon.c
// writes one JSON line per request when FOAMD_CONTRACT_LOG is set) is checked against
// api/openapi.yaml. For each answer: its operation is described (a 2xx on an undescribed route
// or method fails), its status is listed for that operation, its media type is listed for that
// status, and a JSON body validates against the schema (ajv, JSON Schema 2020-12, as OpenAPI 3.1
// uses). Request bodies of successful calls are validated against the requestBody schema too.
// With FIELDS (the diag_fields program), each model's diagnostics schema is also compared with
// the model's own field list: the same names, all required, the same types.
// Usage: node tests/contract/validate.js LOG [api/openapi.yaml [FIELDS]]
'use strict';
const fs = require('fs');
const path = require('path');
const YAML = require('yaml');
const Ajv2020 = require('ajv/dist/2020').default;

const logFile = process.argv[2];
const specFile = process.argv[3] || path.join(__dirname, '..', '..', 'api', 'openapi.yaml');
const fieldsProgram = process.argv[4];
if (!logFile) {
  console.error('usage: validate.js LOG [openapi.yaml]');
  process.exit(2);
}

const doc = YAML.parse(fs.readFileSync(specFile, 'utf8'));
const DOC_ID = 'https://foamd.invalid/openapi.json';
// The whole document is one schema resource so that "#/components/schemas/..." refs resolve;
// strict off because the document's other keys (paths, info, ...) are not schema keywords.
const ajv = new Ajv2020({ strict: false, allErrors: true, validateFormats: false });
ajv.addSchema(Object.assign({}, doc, { $id: DOC_ID }));

function pointer(parts) {
  return '#/' + parts.map((p) => String(p).replace(/~/g, '~0').replace(/\//g, '~1')).join('/');
}
const validators = new Map();
function validatorAt(parts) {
  const key = pointer(parts);
  if (!validators.has(key)) validators.set(key, ajv.compile({ $ref: DOC_ID + key }));
  return validators.get(key);
}
// Follow a local $ref of a response or parameter object; returns [object, pointer parts].
function deref(obj, parts) {
  while (obj && obj.$ref) {
    parts = obj.$ref.replace(/^#\//, '').split('/').map((p) => p.replace(/~1/g, '/').replace(/~0/g, '~'));
    obj = parts.reduce((o, k) => (o ? o[k] : undefined), doc);
  }
  return [obj, parts];
}

const routes = Object.keys(doc.paths).map((tpl) => ({
  tpl,
  re: new RegExp('^' + tpl.replace(/[.]/g, '\\.').replace(/\{[^}]+\}/g, '[^/]+') + '$'),
}));
function findPath(urlPath) {
  const p = urlPath.split('?')[0];
  const hit = routes.find((r) => r.re.test(p));
  return hit ? hit.tpl : null;
}

const failures = [];
const seen = new Map(); // "METHOD tpl" -> Set of statuses
const models = new Set();
let checked = 0;

function fail(e, why) {
  failures.push(`${e.method} ${e.path} -> ${e.status}: ${why}`);
}
function isProblem(e, slug) {
  try {
    const b = JSON.parse(e.body);
    return e.ctype.startsWith('application/problem+json') && (!slug || b.type === `/v1/problems/${slug}`);
  } catch (_) {
    return false;
  }
}
function noteModels(body) {
  const visit = (v) => {
    if (Array.isArray(v)) v.forEach(visit);
    else if (v && typeof v === 'object') {
      if (typeof v.model === 'string' && v.diagnostics) models.add(v.model);
      Object.values(v).forEach(visit);
    }
  };
  visit(body);
}

function checkEntry(e) {
  if (e.unloggable) return fail({ method: '?', path: '?', status: '?' }, 'an answer was not UTF-8');
  const method = e.method.toLowerCase(); // HEAD has operations of its own
  const tpl = findPath(e.path);
  if (!tpl) {
    // probing unknown routes is expected; answering them is not
    if (e.status === 404 && isProblem(e, 'not-found')) return;
    if (e.status === 400 && isProblem(e)) return;
    return fail(e, 'the route is not in the description');
  }
  const item = doc.paths[tpl];
  const op = item[method];
  if (!op) {
    if (e.status === 405 && (e.method === 'HEAD' || isProblem(e, 'method-not-allowed'))) return; // HEAD: no body
    if (e.method === 'OPTIONS' && e.status === 204) return; // CORS preflight, answered by the HTTP layer
    return fail(e, `${method.toUpperCase()} is not described for ${tpl}`);
  }
  const key = `${method.toUpperCase()} ${tpl}`;
  if (!seen.has(key)) seen.set(key, new Set());
  seen.get(key).add(e.status);
  const [resp, rparts] = deref(op.responses[String(e.status)], ['paths', tpl, method, 'responses', String(e.status)]);
  if (!resp) return fail(e, `status ${e.status} is not listed for ${key} (listed: ${Object.keys(op.responses).join(', ')})`);
  checked++;
  if (!resp.content) {
    if (e.body && e.method !== 'HEAD') fail(e, 'a body where the description has none');
    return;
  }
  const media = (e.ctype || '').split(';')[0].trim();
  if (!resp.content[media]) return fail(e, `media type '${media}' is not listed (listed: ${Object.keys(resp.content).join(', ')})`);
  if (e.method === 'HEAD' || !/json$/.test(media)) return;
  let body;
  try {
    body = JSON.parse(e.body);
  } catch (err) {
    return fail(e, `the body is not JSON: ${err.message}`);
  }
  const v = validatorAt(rparts.concat(['content', media, 'schema']));
  if (!v(body)) return fail(e, 'body: ' + ajv.errorsText(v.errors, { separator: '; ' }) + ` in ${e.body.slice(0, 300)}`);
  noteModels(body);
  // one version: the daemon's (CMake's project version) is the description's
  if (tpl === '/v1/health' && e.status === 200 && body.version !== doc.info.version)
    return fail(e, `the daemon is version ${body.version}, the description's info.version ${doc.info.version}`);
  if (media === 'application/problem+json') {
    const slug = String(body.type).replace(/^\/v1\/problems\//, '');
    if (!SLUGS.has(slug)) return fail(e, `problem type '${body.type}' is not in ProblemSlug (so it may have no page)`);
    if (body.status !== e.status) return fail(e, `the problem says status ${body.status}`);
  }
  if (e.status >= 200 && e.status < 300 && e.request && op.requestBody) {
    const [rb, bparts] = deref(op.requestBody, ['paths', tpl, method, 'requestBody']);
    const schema = rb && rb.content && rb.content['application/json'];
    if (!schema) return;
    let req;
    try {
      req = JSON.parse(e.request);
    } catch (_) {
      return fail(e, 'a request body that is not JSON was accepted');
    }
    const rv = validatorAt(bparts.concat(['content', 'application/json', 'schema']));
    if (!rv(req)) fail(e, 'accepted request: ' + ajv.errorsText(rv.errors, { separator: '; ' }) + ` in ${e.request.slice(0, 200)}`);
  }
}

// Each model's diagnostics schema: the MDiagnostics its MSession (a branch of Session's oneOf,
// generated by model_schemas.js) refers to.
function diagnosticsSchemas() {
  const out = {};
  for (const [m, ref] of Object.entries(doc.components.schemas.Session.discriminator.mapping)) {
    const branch = deref({ $ref: ref }, [])[0];
    for (const part of branch.allOf || []) {
      const d = part.properties && part.properties.diagnostics;
      if (d) out[m] = deref(d, [])[0];
    }
  }
  return out;
}
function checkDiagnosticsFields() {
  const declared = JSON.parse(require('child_process').execFileSync(fieldsProgram, { encoding: 'utf8' }));
  const described = diagnosticsSchemas();
  const enumModels = doc.components.schemas.ModelName.enum || [];
  for (const [model, fields] of Object.entries(declared)) {
    const s = described[model];
    if (!s) {
      failures.push(`model ${model}: no diagnostics schema in the description`);
      continue;
    }
    if (!enumModels.includes(model)) failures.push(`model ${model}: not in ModelName's enum`);
    const props = s.properties || {};
    const required = new Set(s.required || []);
    for (const [name, type] of Object.entries(fields)) {
      if (!props[name]) failures.push(`${model} diagnostics: field ${name} (${type}) is not described`);
      else if (props[name].type !== type) failures.push(`${model} diagnostics: ${name} is ${type}, described as ${props[name].type}`);
      if (!required.has(name)) failures.push(`${model} diagnostics: ${name} is always reported but not required`);
    }
    for (const name of Object.keys(props))
      if (!(name in fields)) failures.push(`${model} diagnostics: ${name} is described but the model has no such field`);
    if (s.additionalProperties !== false) failures.push(`${model} diagnostics: additionalProperties must be false`);
  }
  for (const m of Object.keys(described))
    if (!(m in declared)) failures.push(`the description has diagnostics for ${m}, which the core does not have`);
  console.log(`diagnostics schemas compared with the core's field lists: ${Object.keys(declared).join(', ')}`);
}
if (fieldsProgram) checkDiagnosticsFields();

// The description against the server's routes table (server/http.c, { "pattern", "METHOD",
// handler, open } rows): every route is described and every described operation is routed,
// an open route (no token needed) is exactly one with "security: []", and every operation
// lists the statuses any request can get before its handler runs (http.c refuse_head and
// dispatch: 400 bad-request, 421 misdirected-request, 413 body-too-large and 415
// unsupported-media-type for a body on any route, 503 out-of-memory when the body or the
// answer cannot be held) and, when it needs a token, 401. The server answers HEAD on every GET
// route (http.c routes HEAD as GET): each GET has a head operation with the same statuses.
const ALWAYS = ['400', '413', '415', '421', '503'];
function checkRoutes(httpC) {
  const src = fs.readFileSync(httpC, 'utf8');
  const table = src.slice(src.indexOf('static const route routes[]'));
  const rows = [...table.slice(0, table.indexOf('};')).matchAll(/\{"([^"]+)", "([A-Z]+)", \w+, (true|false)\}/g)];
  if (rows.length < 10) failures.push(`only ${rows.length} routes read from ${httpC}`);
  const routed = new Set();
  for (const [, pattern, method, open] of rows) {
    // the table's "*" segment is the description's {param}
    const tpl = Object.keys(doc.paths).find((t) => t.replace(/\{[^}]+\}/g, '*') === pattern);
    const op = tpl && doc.paths[tpl][method.toLowerCase()];
    if (!op) {
      failures.push(`route ${method} ${pattern} (server/http.c) is not in the description`);
      continue;
    }
    routed.add(`${method} ${tpl}`);
    if (method === 'GET') {
      const head = doc.paths[tpl].head;
      if (!head) failures.push(`HEAD ${tpl} is answered (as GET) but not described`);
      else {
        routed.add(`HEAD ${tpl}`);
        const a = Object.keys(op.responses).join(' '),
          b = Object.keys(head.responses).join(' ');
        if (a !== b) failures.push(`HEAD ${tpl} lists ${b}, its GET ${a}`);
        if (JSON.stringify(head.security) !== JSON.stringify(op.security)) failures.push(`HEAD ${tpl}: security differs from its GET's`);
      }
    }
    const security = op.security || doc.security || [];
    const isOpen = security.length === 0;
    if (isOpen !== (open === 'true'))
      failures.push(`${method} ${tpl}: the server ${open === 'true' ? 'needs no' : 'needs a'} token, the description says it ${isOpen ? 'needs none' : 'needs one'}`);
    const listed = Object.keys(op.responses);
    const need = isOpen ? ALWAYS : ALWAYS.concat(['401']);
    for (const st of need) if (!listed.includes(st)) failures.push(`${method} ${tpl}: status ${st}, which any request can get, is not listed`);
  }
  for (const [tpl, item] of Object.entries(doc.paths))
    for (const m of ['get', 'head', 'post', 'delete', 'put', 'patch'])
      if (item[m] && !routed.has(`${m.toUpperCase()} ${tpl}`)) failures.push(`${m.toUpperCase()} ${tpl} is described but not in the routes table`);
  console.log(`${rows.length} routes of ${path.relative(process.cwd(), httpC)} compared with the description`);
}
checkRoutes(path.join(path.dirname(specFile), '..', 'server', 'http.c'));
const SLUGS = new Set(doc.components.schemas.ProblemSlug.enum);

const lines = fs.existsSync(logFile) ? fs.readFileSync(logFile, 'utf8').split('\n').filter(Boolean) : [];
for (const l of lines) {
  let e;
  try {
    e = JSON.parse(l);
  } catch (err) {
    failures.push(`unreadable log line: ${l.slice(0, 120)}`);
    continue;
  }
  checkEntry(e);
}

// The check must have had something to check: enough answers, and sessions of every model
// the description has diagnostics for (so each model's diagnostics schema was exercised).
if (checked < 100) failures.push(`only ${checked} answers were checked (is FOAMD_CONTRACT_LOG set for the API tests?)`);
for (const m of ['meanfield', 'network', 'kinetic'])
  if (!models.has(m)) failures.push(`no ${m} session answer was checked`);

const ops = [...seen.keys()].sort();
console.log(`${lines.length} exchanges, ${checked} answers checked against ${path.relative(process.cwd(), specFile)}`);
for (const k of ops) console.log(`  ${k}: ${[...seen.get(k)].sort().join(' ')}`);
const undescribed = [];
for (const [tpl, item] of Object.entries(doc.paths))
  for (const m of ['get', 'head', 'post', 'delete', 'put', 'patch'])
    if (item[m] && !seen.has(`${m.toUpperCase()} ${tpl}`)) undescribed.push(`${m.toUpperCase()} ${tpl}`);
if (undescribed.length) console.log(`not exercised by the API tests: ${undescribed.join(', ')}`);
if (failures.length) {
  console.error(`${failures.length} breaks of the contract:`);
  const shown = failures.slice(0, Number(process.env.CONTRACT_SHOW) || 50);
  for (const f of shown) console.error('  ' + f);
  if (failures.length > shown.length) console.error(`  ... and ${failures.length - shown.length} more`);
  process.exit(1);
}
console.log('contract holds');
