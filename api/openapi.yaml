openapi: 3.1.0
info:
  title: foamd
  version: 0.1.0
  description: >
    Simulation server for two-dimensional foams coarsening by edge rupture (meanfield,
    network and kinetic models). Every error is application/problem+json (RFC 9457) with
    type, title, status and detail. With --tokens every route but /v1/health needs
    "Authorization: Bearer TOKEN"; sessions are private to the user who created them.
servers:
  - url: http://127.0.0.1:8080
paths:
  /v1/health:
    get:
      summary: Liveness and version.
      responses:
        "200":
          description: Serving.
          content:
            application/json:
              schema:
                type: object
                required: [status, version]
                properties:
                  status: {type: string, const: ok}
                  version: {type: string}
  /v1/models:
    get:
      summary: Every model with its presets and options (types, bounds, defaults).
      responses:
        "200":
          description: The models.
          content:
            application/json:
              schema:
                type: object
                properties:
                  models: {type: array, items: {$ref: "#/components/schemas/ModelClass"}}
        "401": {$ref: "#/components/responses/Problem"}
  /metrics:
    get:
      summary: Prometheus text metrics (sessions by model, requests by route and status, ruptures, step durations, session memory).
      responses:
        "200":
          description: Metrics.
          content:
            text/plain: {schema: {type: string}}
        "401": {$ref: "#/components/responses/Problem"}
  /v1/sessions:
    get:
      summary: The caller's sessions.
      responses:
        "200":
          description: Sessions in creation order.
          content:
            application/json:
              schema:
                type: object
                properties:
                  sessions: {type: array, items: {$ref: "#/components/schemas/Session"}}
        "401": {$ref: "#/components/responses/Problem"}
    post:
      summary: Create a session from a preset.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/CreateSession"}
      responses:
        "201":
          description: Created.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Session"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "429": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      summary: One session (its last consistent state, also while a step runs).
      responses:
        "200":
          description: The session.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Session"}
        "404": {$ref: "#/components/responses/Problem"}
    delete:
      summary: Delete a session (a running step is cancelled).
      responses:
        "204": {description: Deleted.}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}/step:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    post:
      summary: Advance by ruptures, to a time, or by a time. Waits for the end whatever the size; wait=false or Prefer respond-async runs it as an operation (202 with Location and Retry-After) to poll and cancel.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                ruptures: {type: integer, minimum: 0, maximum: 9223372036854775807}
                until_time: {type: number, minimum: 0, maximum: 1.0e9}
                time: {type: number, minimum: 0, maximum: 1.0e9, description: advance t by this much}
                wait: {type: boolean, default: true}
              description: exactly one of ruptures, until_time, time
      responses:
        "200":
          description: Done; the session plus what this call did.
          content:
            application/json:
              schema:
                allOf:
                  - $ref: "#/components/schemas/Session"
                  - type: object
                    properties:
                      performed: {type: integer, description: ruptures done by this call (fewer than asked only if the chain absorbed or a time target was reached)}
                      stop: {type: string, enum: [done, time, absorbed, numeric, cancelled]}
        "202":
          description: Running as an operation; poll GET /v1/sessions/{id}.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Session"}
        "400": {$ref: "#/components/responses/Problem"}
        "404": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}/cancel:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    post:
      summary: Cancel the running step; answers once the session holds the consistent state reached.
      responses:
        "200":
          description: The session; cancelled says whether a step was running.
          content:
            application/json:
              schema:
                allOf:
                  - $ref: "#/components/schemas/Session"
                  - type: object
                    properties:
                      cancelled: {type: boolean}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}/histogram:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      summary: n-gon counts and fractions (count / cells), nonzero entries only, ascending side number.
      responses:
        "200":
          description: The histogram.
          content:
            application/json:
              schema:
                type: object
                properties:
                  ruptures: {type: integer}
                  time: {type: number}
                  cells: {type: number}
                  initial_cells: {type: integer}
                  counts: {type: object, additionalProperties: {type: number}, description: side number (string) -> count (integer for stochastic models, real for kinetic)}
                  fractions: {type: object, additionalProperties: {type: number}}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}/gel:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      summary: Gel fraction (largest cell's share of all sides).
      responses:
        "200":
          description: The gel fraction.
          content:
            application/json:
              schema:
                type: object
                properties:
                  ruptures: {type: integer}
                  time: {type: number}
                  gel_fraction: {type: number}
                  max_sides: {type: number}
                  total_sides: {type: number}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/sessions/{id}/snapshot.svg:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}}
    get:
      summary: SVG picture of a network session created with geometry true.
      responses:
        "200":
          description: The picture.
          content:
            image/svg+xml: {schema: {type: string}}
        "404": {$ref: "#/components/responses/Problem"}
        "409": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
components:
  responses:
    Problem:
      description: An error.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: "/v1/problems/<slug>, e.g. malformed-json, invalid-field, out-of-range, unknown-model, unknown-preset, unknown-session, limit-exceeded, session-busy, no-geometry, body-too-large, unauthorized, method-not-allowed"}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
    CreateSession:
      type: object
      required: [model, preset]
      properties:
        model: {type: string, description: "meanfield, network or kinetic (see /v1/models)"}
        preset: {type: string}
        cells: {type: integer, minimum: 1, description: "N; limited by --max-cells-MODEL; implied by the histogram for preset custom"}
        seed: {type: integer, minimum: 0, maximum: 4294967294, description: chosen by the daemon and reported when absent}
      additionalProperties:
        description: model options as listed by /v1/models (e.g. histogram, domain, geometry, equations); unknown fields are refused
    Operation:
      type: object
      properties:
        state: {type: string, enum: [running, done, cancelled, failed]}
        ruptures_done: {type: integer}
        target_ruptures: {type: [integer, "null"]}
        until_time: {type: [number, "null"]}
        elapsed_seconds: {type: number}
        eta_seconds: {type: [number, "null"]}
        stop: {type: string, enum: [done, time, absorbed, numeric, cancelled, failed]}
        error: {type: string}
    Session:
      type: object
      required: [id, model, preset, seed, initial_cells, cells, ruptures, time, absorbed]
      properties:
        id: {type: string}
        model: {type: string}
        preset: {type: string}
        seed: {type: integer}
        initial_cells: {type: integer}
        cells: {type: number}
        ruptures: {type: integer}
        time: {type: number, description: ruptures / initial_cells}
        absorbed: {type: boolean}
        total_sides: {type: number}
        max_sides: {type: number}
        gel_fraction: {type: number}
        memory_bytes: {type: integer}
        busy: {type: boolean}
        options: {type: object}
        diagnostics: {type: object, description: model-specific figures (solver status, defects, rupturable edges, ...)}
        operation: {oneOf: [{type: "null"}, {$ref: "#/components/schemas/Operation"}]}
    ModelClass:
      type: object
      properties:
        name: {type: string}
        presets: {type: array, items: {type: string}}
        options:
          type: array
          items:
            type: object
            properties:
              name: {type: string}
              type: {type: string, enum: [integer, number, boolean, string, histogram]}
              default: {type: string}
              min: {type: number}
              max: {type: number}
              choices: {type: array, items: {type: string}}
              doc: {type: string}
