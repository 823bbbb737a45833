// tour.ts -- the API tour of docs/api.md as a typed client: openapi-fetch over the types
// openapi-typescript generates from api/openapi.yaml, with no cast anywhere, so that every
// field read and every body sent is checked by tsc against the description. For each model it
// creates a session with that model's own options, steps it (by ruptures, to a time, by a time
// span), reads the histogram, the gel measures, the recorded series and the model's own
// diagnostics; then it runs an ensemble and reads its result. Every answer is checked against
// what it must be (statuses, the grid's times, fractions summing to 1, ...): run.js runs it
// against a real foamd. Usage: node tour.js BASE_URL
import createClient from "openapi-fetch";
import type { components, paths } from "./api";

type Schemas = components["schemas"];
type Session = Schemas["Session"];
// the little of Node this program uses (no @types/node needed)
declare const process: { argv: string[]; exit(code: number): never };

const base = process.argv[2];
if (!base) throw new Error("usage: node tour.js BASE_URL");
// the JSON answers and problems (series and results are also served as CSV, "text/csv")
const api = createClient<paths, "application/json" | "application/problem+json">({ baseUrl: base });

let checks = 0;
function check(ok: boolean, what: string): void {
  checks++;
  if (!ok) throw new Error(`check failed: ${what}`);
}
function near(a: number, b: number, tol: number, what: string): void {
  check(Math.abs(a - b) <= tol, `${what}: ${a}, not ${b} within ${tol}`);
}

// Create, step three ways, read everything back; returns the session after its last step.
async function tour(body: Schemas["CreateSession"], until: number): Promise<Session> {
  const created = await api.POST("/v1/sessions", { body });
  check(created.response.status === 201 && created.data !== undefined, `create ${body.model}: ${created.response.status}`);
  if (!created.data) throw new Error("unreachable");
  const s = created.data;
  check(s.model === body.model && s.ruptures === 0 && s.operation === null, `${s.model}: a new session`);
  const id = { params: { path: { id: s.id } } };

  const r1 = await api.POST("/v1/sessions/{id}/step", { ...id, body: { ruptures: 50 } });
  check(r1.response.status === 200 && r1.data?.performed === 50 && r1.data.stop === "done", `${s.model}: 50 ruptures`);
  const r2 = await api.POST("/v1/sessions/{id}/step", { ...id, body: { time: 0.05 } });
  check(r2.response.status === 200 && r2.data?.stop === "time", `${s.model}: a time span`);
  const r3 = await api.POST("/v1/sessions/{id}/step", { ...id, body: { until_time: until, wait: true } });
  if (!r3.data) throw new Error(`${s.model}: step to ${until}: ${r3.response.status}`);
  const after = r3.data;
  near(after.time, until, 1 / after.initial_cells, `${s.model}: time after the step`);

  const h = await api.GET("/v1/sessions/{id}/histogram", id);
  if (!h.data) throw new Error(`${s.model}: histogram ${h.response.status}`);
  const total = Object.values(h.data.fractions).reduce((a, b) => a + b, 0);
  near(total, 1, 1e-9, `${s.model}: the fractions sum`);
  check(h.data.ruptures === after.ruptures, `${s.model}: the histogram's ruptures`);

  const g = await api.GET("/v1/sessions/{id}/gel", id);
  if (!g.data) throw new Error(`${s.model}: gel ${g.response.status}`);
  check(g.data.gel_fraction >= 0 && g.data.gel_fraction <= 1 && g.data.gel_fraction === after.gel_fraction, `${s.model}: gel fraction`);
  check(g.data.max_sides <= g.data.total_sides, `${s.model}: max_sides <= total_sides`);

  const ser = await api.GET("/v1/sessions/{id}/series", { params: { path: { id: s.id }, query: { format: "json" } } });
  if (!ser.data) throw new Error(`${s.model}: series ${ser.response.status}`);
  const series = ser.data;
  const reached = series.times.filter((t) => t <= after.time).length;
  check(series.points === reached, `${s.model}: ${series.points} points, ${reached} times reached`);
  check(series.t.length === series.points && series.cells.length === series.points, `${s.model}: one value per point`);
  const p3 = series["p3"];
  check(p3 !== undefined && p3.length === series.points, `${s.model}: the p3 column`);
  check(series.provenance.model === s.model && series.provenance.spec_sha256.length === 64, `${s.model}: provenance`);
  return after;
}

async function main(): Promise<void> {
  const models = await api.GET("/v1/models");
  check(models.data?.models.length === 3, "three models");

  // meanfield: the custom preset's histogram option
  const mf = await tour(
    { model: "meanfield", preset: "custom", seed: 7, histogram: { "5": 300, "6": 400, "7": 300 }, record: { every: 0.1, to: 0.5, K: 8 } },
    0.5
  );
  if (mf.model !== "meanfield") throw new Error("not meanfield");
  check(mf.diagnostics.distinct_sides >= 1 && mf.diagnostics.cells_4plus <= mf.cells, "meanfield diagnostics");
  check(mf.options.histogram?.["6"] === 400, "meanfield options echo the histogram");

  // network: domain, rules, geometry, Lloyd iterations
  const net = await tour(
    { model: "network", preset: "voronoi", cells: 400, seed: 3, domain: "torus", geometry: true, lloyd: 1, rules: "typical", record: [0.1, 0.2] },
    0.3
  );
  if (net.model !== "network") throw new Error("not network");
  check(net.diagnostics.domain === "torus" && net.diagnostics.geometry && net.diagnostics.rules === "typical", "network diagnostics");
  check(net.diagnostics.rupturable_edges > 0 && net.diagnostics.islands === 0, "network edges");
  check(net.options.domain === "torus" && net.options.lloyd === 1, "network options");

  // kinetic: the ODE's own options
  const kin = await tour(
    { model: "kinetic", preset: "hex", cells: 1000, stepper: "rk8pd", rtol: 1e-9, equations: "gel", record: { times: [0.1, 0.2], K: 10 } },
    0.2
  );
  if (kin.model !== "kinetic") throw new Error("not kinetic");
  check(kin.diagnostics.stepper === "rk8pd" && kin.diagnostics.equations === "gel", "kinetic diagnostics");
  near(kin.diagnostics.t, 0.2, 1e-12, "kinetic t");
  check(kin.diagnostics.m0 > 0 && kin.diagnostics.m0 <= 1 && kin.diagnostics.steps > 0, "kinetic moments and steps");
  check(kin.options.rtol === 1e-9, "kinetic options");

  // an ensemble and its result
  const e = await api.POST("/v1/ensembles", {
    body: { model: "meanfield", preset: "hex", cells: 500, seed: 11, replicas: 4, K: 8, times: { from: 0, to: 0.4, every: 0.1 } },
  });
  if (!e.data) throw new Error(`ensemble: ${e.response.status}`);
  check(e.response.status === 202 && e.data.replicas === 4, "ensemble queued");
  const eid = { params: { path: { id: e.data.id } } };
  let state: Schemas["EnsembleState"] = e.data.state;
  for (let i = 0; i < 600 && (state === "queued" || state === "running"); i++) {
    await new Promise((r) => setTimeout(r, 20));
    const g = await api.GET("/v1/ensembles/{id}", eid);
    if (!g.data) throw new Error(`ensemble: ${g.response.status}`);
    state = g.data.state;
  }
  check(state === "done", `ensemble ${state}`);
  const res = await api.GET("/v1/ensembles/{id}/result", eid);
  if (!res.data) throw new Error(`ensemble result: ${res.response.status}`);
  const want = [0, 0.1, 0.2, 0.3, 0.4];
  check(res.data.times.length === 5 && res.data.times.every((t, i) => t === want[i]), `the grid's times: ${res.data.times}`);
  check(res.data.mean.t.every((t, i) => t === want[i]), `the mean time column: ${res.data.mean.t}`);
  const p6 = res.data.mean["p6"];
  check(p6 !== undefined && p6[0] === 1, "every cell of hex is a hexagon at t = 0");
  check(res.data.se.cells.length === 5 && res.data.replicas === 4, "standard errors");

  // a refusal is typed too: problem+json
  const bad = await api.POST("/v1/sessions/{id}/step", { params: { path: { id: "nosuch" } }, body: { ruptures: 1 } });
  check(bad.response.status === 404 && bad.error?.type === "/v1/problems/unknown-session", "an unknown session");
  console.log(`client-ts tour: ${checks} passed, 0 failed`);
}

main().catch((err: unknown) => {
  console.error(err instanceof Error ? err.message : err);
  process.exit(1);
});
