// wrong.ts -- wrong uses the generated types must refuse: each line after a
// `@ts-expect-error` has to be a type error, or tsc fails on the directive itself ("Unused
// '@ts-expect-error' directive"). So this file type-checks exactly when the description is
// tight enough for a generated client to catch each mistake. The last lines are the right uses
// beside them, which must type-check.
import createClient from "openapi-fetch";
import type { components, paths } from "./api";

type S = components["schemas"];
const api = createClient<paths>({ baseUrl: "http://127.0.0.1:1" });

// @ts-expect-error rules is a network option, not meanfield's
export const otherModelsOption: S["CreateSession"] = { model: "meanfield", preset: "hex", rules: "relaxed" };
// @ts-expect-error a misspelt option (domain)
export const misspelt: S["CreateSession"] = { model: "network", preset: "voronoi", domian: "torus" };
// @ts-expect-error a choice the option does not have
export const badChoice: S["CreateSession"] = { model: "network", preset: "voronoi", domain: "klein" };
// @ts-expect-error an option of the wrong type
export const badType: S["CreateSession"] = { model: "kinetic", preset: "hex", rtol: "1e-8" };
// @ts-expect-error a preset of another model
export const otherPreset: S["CreateSession"] = { model: "meanfield", preset: "4.8.8" };
// @ts-expect-error an ensemble with a network option on kinetic
export const ensembleOption: S["CreateEnsemble"] = { model: "kinetic", preset: "hex", times: [1], geometry: true };
// @ts-expect-error two step targets
export const twoTargets: S["StepRequest"] = { ruptures: 1, time: 2 };
// @ts-expect-error no step target
export const noTarget: S["StepRequest"] = { wait: false };

export function otherDiagnostics(s: S["Session"]): number {
  if (s.model === "meanfield")
    // @ts-expect-error the network's diagnostics read off a meanfield session
    return s.diagnostics.rupturable_edges;
  return 0;
}

export async function throughTheClient(): Promise<void> {
  // @ts-expect-error a misspelt option in a request the client sends
  await api.POST("/v1/sessions", { body: { model: "kinetic", preset: "hex", stepper: "cvode", n_mx: 64 } });
  // @ts-expect-error two step targets in a request the client sends
  await api.POST("/v1/sessions/{id}/step", { params: { path: { id: "s1" } }, body: { ruptures: 1, until_time: 2 } });
}

// the right uses beside them
export const right: S["CreateSession"][] = [
  { model: "meanfield", preset: "hex" },
  { model: "network", preset: "voronoi", domain: "torus", rules: "relaxed" },
  { model: "kinetic", preset: "custom", histogram: { "6": 1 }, stepper: "cvode" },
];
export const rightSteps: S["StepRequest"][] = [{ ruptures: 1 }, { time: 2, wait: false }, { until_time: 3 }];
