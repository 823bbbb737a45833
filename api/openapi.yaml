openapi: 3.1.0
info:
  title: foamd
  version: 0.2.0
  summary: Simulations of two-dimensional foams coarsening by edge rupture, over HTTP.
  description: |
    foamd holds simulation sessions of three models (meanfield, network, kinetic; see
    `GET /v1/models`) and steps them on request. A session is created from a preset, advanced
    by a number of ruptures, to a time or by a time span, and read back as a histogram of
    n-gons, gel measures or (network with geometry) an SVG picture.

    Every error is `application/problem+json` (RFC 9457) with `type`, `title`, `status` and
    `detail`; each `type` is a page (`GET /v1/problems/{slug}`) saying what it means and what
    to do. Request bodies must be `Content-Type: application/json` (415 otherwise). Only
    loopback `Host` names are accepted unless `--allow-host` names more (421 otherwise).
    Every operation lists these and the statuses any request can get before its handler runs
    (400, 413 and 415 for a body on any route, 421, 503 out-of-memory, and 401 where a token
    is needed). A request head or body slower than `--header-deadline` or `--request-deadline`
    has its connection closed without an answer; a head too large for libmicrohttpd gets that
    library's own text/html 414 or 431 (it has no hook for their bodies), outside this contract.

    With `--tokens` every route but health, this description, the problem pages and the
    dashboard's files needs `Authorization: Bearer TOKEN`; sessions are private to the user who
    created them. Without `--tokens` no route needs one (the `{}` alternative of `security`).

    Every GET operation has its HEAD twin: the same status and headers, without the body.
    Numbers are written in their shortest round-trip form, in JSON and in CSV alike (0.1, not
    0.10000000000000001).

    This file is the contract the API tests are checked against (tests/contract): every
    answer they receive has a status listed here for its operation and a body valid against
    its schema.
  # The repository has no LICENSE file yet: MIT is a placeholder for the maintainers to confirm.
  license:
    name: MIT
    identifier: MIT
  contact:
    name: foamd maintainers
servers:
  - url: http://127.0.0.1:8080
    description: the default loopback address
# Without --tokens no token is needed: the empty alternative ({}) says so.
security:
  - bearer: []
  - {}
tags:
  - name: server
    description: Health, models, metrics and this description.
  - name: sessions
    description: Creating, stepping, reading and deleting sessions.
  - name: series
    description: A session's time series, recorded inside its steps.
  - name: ensembles
    description: Replicas of one spec run in the background, reduced to mean and standard error.
  - name: dashboard
    description: The browser dashboard served by foamd itself.
  - name: problems
    description: The pages behind each problem type.
paths:
  /v1/health:
    get:
      operationId: getHealth
      tags: [server]
      summary: Liveness, version and the versions of the libraries foamd runs with.
      security: []
      responses:
        "200":
          description: Serving.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetHealth
      tags: [server]
      summary: The GET's status and headers, without the body.
      security: []
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/openapi.yaml:
    get:
      operationId: getOpenApi
      tags: [server]
      summary: This description, as the running binary was built with it.
      security: []
      responses:
        "200":
          description: The OpenAPI document.
          content:
            application/yaml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetOpenApi
      tags: [server]
      summary: The GET's status and headers, without the body.
      security: []
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/problems/{slug}:
    parameters:
      - name: slug
        in: path
        required: true
        description: The last part of a problem's `type`.
        example: not-found
        schema: {$ref: "#/components/schemas/ProblemSlug"}
    get:
      operationId: getProblemPage
      tags: [problems]
      summary: What a problem type means and what to do about it.
      security: []
      responses:
        "200":
          description: A short human-readable page.
          content:
            text/html:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetProblemPage
      tags: [problems]
      summary: The GET's status and headers, without the body.
      security: []
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/models:
    get:
      operationId: listModels
      tags: [server]
      summary: Every model with its presets and options (types, bounds, defaults).
      responses:
        "200":
          description: The models.
          content:
            application/json:
              schema:
                type: object
                required: [models]
                additionalProperties: false
                properties:
                  models:
                    type: array
                    items: {$ref: "#/components/schemas/ModelClass"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headListModels
      tags: [server]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /metrics:
    get:
      operationId: getMetrics
      tags: [server]
      summary: Prometheus text metrics (sessions by model, requests by route and status, ruptures, step durations, session memory).
      responses:
        "200":
          description: Metrics in the Prometheus text format 0.0.4.
          content:
            text/plain:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetMetrics
      tags: [server]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions:
    get:
      operationId: listSessions
      tags: [sessions]
      summary: The caller's sessions, in creation order.
      responses:
        "200":
          description: The sessions.
          content:
            application/json:
              schema:
                type: object
                required: [sessions]
                additionalProperties: false
                properties:
                  sessions:
                    type: array
                    items: {$ref: "#/components/schemas/Session"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headListSessions
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    post:
      operationId: createSession
      tags: [sessions]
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
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "500": {$ref: "#/components/responses/InternalServerError"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getSession
      tags: [sessions]
      summary: One session (its last consistent state, also while a step runs).
      parameters:
        - name: include
          in: query
          required: false
          description: >-
            foam: options carry an imported foam itself; without it (and in lists, step answers
            and events) a foam option is {sha256, bytes}, the SHA-256 and length of its
            canonical JSON (as spec_sha256). provenance.spec always refers to it so.
          schema: {type: string, enum: [foam]}
      responses:
        "200":
          description: The session.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Session"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSession
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    delete:
      operationId: deleteSession
      tags: [sessions]
      summary: Delete a session (a running step is cancelled).
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/step:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    post:
      operationId: stepSession
      tags: [sessions]
      summary: Advance by ruptures, to a time, or by a time span.
      description: |
        A step waits by default, whatever its size (the connection is held, no worker is),
        and answers 200 with the session and what this call did. With `"wait": false` or
        `Prefer: respond-async` it answers 202 at once: the step runs as an operation to poll
        at `Location` (the session) and to cancel with `POST .../cancel`.
      parameters:
        - name: Prefer
          in: header
          required: false
          description: "`respond-async` asks for a 202 answer, like `\"wait\": false`."
          schema: {type: string, examples: [respond-async]}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/StepRequest"}
      responses:
        "200":
          description: Done; the session plus what this call did.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/StepResult"}
        "202":
          description: Running as an operation; poll the session at Location.
          headers:
            Location:
              description: The session's path.
              schema: {type: string}
            Retry-After:
              description: Seconds before the first poll is worth it.
              schema: {type: integer, minimum: 0}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Session"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "500": {$ref: "#/components/responses/InternalServerError"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/cancel:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    post:
      operationId: cancelStep
      tags: [sessions]
      summary: Cancel the running step; answers once the session holds the consistent state reached.
      requestBody:
        required: false
        description: None, or an empty object; malformed JSON is 400, a field 422 (nothing is cancelled then).
        content:
          application/json:
            schema: {type: object, maxProperties: 0}
      responses:
        "200":
          description: The session; cancelled says whether a step was running.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CancelResult"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/histogram:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getHistogram
      tags: [sessions]
      summary: n-gon counts and fractions (count / cells), nonzero entries only, ascending side number.
      responses:
        "200":
          description: The histogram.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Histogram"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetHistogram
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/gel:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getGel
      tags: [sessions]
      summary: Gel measures (the largest cell's share of all sides).
      responses:
        "200":
          description: The gel measures.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Gel"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetGel
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/snapshot.svg:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getSnapshot
      tags: [sessions]
      summary: SVG picture of a network session created with geometry true.
      responses:
        "200":
          description: The picture.
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSnapshot
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/plot.svg:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
      - {$ref: "#/components/parameters/PlotQuantity"}
      - {$ref: "#/components/parameters/PlotAgainst"}
      - {$ref: "#/components/parameters/PlotSides"}
      - {$ref: "#/components/parameters/PlotTimes"}
      - {$ref: "#/components/parameters/PlotPaths"}
    get:
      operationId: getSessionPlotSVG
      tags: [sessions]
      summary: A plot of the session's recorded series (SVG)
      description: >-
        Drawn off the HTTP workers; it holds one of max-renders slots until sent and its bytes
        count against memory-budget. 422 invalid-plot names what the numbers do not hold (an
        unknown parameter or quantity, n outside 3..K, a time not recorded).
      responses:
        "200":
          description: "The plot: one 640 x 360 chart; every line carries the numbers it draws (data-x, data-y, data-se) and the plot area its scale (data-x0, data-x1, data-y0, data-y1, data-left, data-top, data-width, data-height)."
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionPlotSVG
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/plot.csv:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
      - {$ref: "#/components/parameters/PlotQuantity"}
      - {$ref: "#/components/parameters/PlotAgainst"}
      - {$ref: "#/components/parameters/PlotSides"}
      - {$ref: "#/components/parameters/PlotTimes"}
      - {$ref: "#/components/parameters/PlotPaths"}
    get:
      operationId: getSessionPlotCSV
      tags: [sessions]
      summary: A plot of the session's recorded series (CSV of the plotted numbers)
      description: >-
        Drawn off the HTTP workers; it holds one of max-renders slots until sent and its bytes
        count against memory-budget. 422 invalid-plot names what the numbers do not hold (an
        unknown parameter or quantity, n outside 3..K, a time not recorded).
      responses:
        "200":
          description: "The numbers the plot draws: group,key,role,replica,x,y,se, one row per point (role mean, path or value; replica for a path; se for a mean with a band)."
          content:
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionPlotCSV
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/snapshots.svg:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
      - name: ruptures
        in: query
        required: true
        description: "Ascending rupture counts, from the session's own count on, at most max-snapshots of them: 0,250,500."
        schema: {type: string}
      - name: columns
        in: query
        required: false
        description: States per row, 1..16 (default 3).
        schema: {type: string}
    get:
      operationId: getSessionSnapshotsSVG
      tags: [sessions]
      summary: Several states of one sample path G(m) (a copy of the session stepped; the session is unchanged).
      description: >-
        The session's model is copied (a checkpoint), and a thread of its own steps the copy to
        each count and draws it (network sessions with geometry). 422 invalid-plot for counts it
        cannot reach, no-geometry without a picture; 409 while a step runs.
      responses:
        "200":
          description: "The states side by side, each a nested snapshot picture in a <g class=\"snapshot\"> carrying data-ruptures, data-cells, data-t and data-gel."
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionSnapshotsSVG
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/snapshots.csv:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
      - name: ruptures
        in: query
        required: true
        description: "Ascending rupture counts, from the session's own count on, at most max-snapshots of them: 0,250,500."
        schema: {type: string}
      - name: columns
        in: query
        required: false
        description: States per row, 1..16 (default 3).
        schema: {type: string}
    get:
      operationId: getSessionSnapshotsCSV
      tags: [sessions]
      summary: Several states of one sample path G(m) (a copy of the session stepped; the session is unchanged).
      description: >-
        The session's model is copied (a checkpoint), and a thread of its own steps the copy to
        each count and draws it (network sessions with geometry). 422 invalid-plot for counts it
        cannot reach, no-geometry without a picture; 409 while a step runs.
      responses:
        "200":
          description: "ruptures,cells,sides,count: the side-number histogram of each state."
          content:
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionSnapshotsCSV
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/statistics:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getSessionStatistics
      tags: [sessions]
      summary: Statistics of the current state, as the model computes them.
      description: >-
        Computed off the HTTP workers (once for the readers that ask at the same time, bounded by
        --max-renders and counted against --memory-budget: 503 limit-exceeded otherwise).
        Every model: cells, mean_sides, mu2 (variance of the side number). Network sessions add
        aboav_weaire (rows n, cells, m, n_m), aboav_a, aboav_mu2, weaire_mean_n_m, m_uncorrelated,
        neighbour_side_correlation and, with geometry, lewis (rows n, cells, mean_area,
        area_over_mean, mean_perimeter), lewis_slope, lewis_intercept, area_total, area_gini,
        cells_nonpositive_area, perimeter_mean, perimeter_distribution (rows lo, hi, cells).
        Quantities undefined in the state (a fit over one side number) are absent.
      responses:
        "200":
          description: Scalars as members, tables as arrays of row objects.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Statistics"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionStatistics
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/record:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    post:
      operationId: recordSeries
      tags: [series]
      summary: Start (or replace) the session's time series; answers the series so far.
      description: |
        The session records t, cells, gel_fraction (and, for kinetic, error_estimate) and
        p_3..p_K at each recording time its steps pass, at exact rupture counts whatever the
        steps' sizes. Times already passed are taken from the current state. A create request
        may carry the same value as `"record"`. A grid {every, from, to} gives the decimal times it
        names (from + i x every: 0.3, not 0.30000000000000004), each point taken at the rupture
        count of its time (the first whose time ruptures / initial_cells reaches it). With `--data-dir` the answer comes once the
        recording is stored (503 storage-full or storage-failed if it cannot be, the session
        then recording as before); a step asked for meanwhile is 409.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/RecordRequest"}
      responses:
        "200":
          description: The series so far.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Series"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/series:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
      - {$ref: "#/components/parameters/Format"}
    get:
      operationId: getSeries
      tags: [series]
      summary: The session's recorded points, as JSON columns or CSV (`?format=csv` or `Accept text/csv`).
      description: >-
        Built off the HTTP workers, once for the readers that ask for the same points at the same
        time, and counted against --memory-budget until the last of them has been sent it (503
        limit-exceeded when it does not fit, or when --max-renders answers are being built). 409
        session-busy if the session starts another recording while its answer is being built.
      responses:
        "200":
          description: The points recorded so far (JSON carries the session's provenance; CSV has a header row and one row per point).
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Series"}
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSeries
      tags: [series]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/sessions/{id}/events:
    parameters:
      - {$ref: "#/components/parameters/SessionId"}
    get:
      operationId: getSessionEvents
      tags: [sessions]
      summary: Live progress of the session as Server-Sent Events.
      description: >-
        An open-ended text/event-stream. Every event has an id (1, 2, ... per session) and a
        JSON data line. "progress" after every chunk of a running step (state, done, target,
        ruptures, time, cells, gel_fraction); "point" for each recorded series point as it is
        taken (index, time, and the columns of GET .../series); "end" when a step ends (as
        progress, with stop); "closed" when the session is deleted, after which the stream ends.
        A stream starts with the events after it opened; with Last-Event-ID it resumes after
        that event. The session keeps its last --event-ring events: a client further behind
        gets a "reset" event (data missed_after) and should refetch the session and its series.
        A comment line is sent on an idle stream every --event-heartbeat-ms. Streams are
        limited in all (--max-event-streams, 503), per user (--max-event-streams-per-user, 429)
        and per client address (--max-event-streams-per-address, always below
        --max-connections-per-address, 503); a stream whose client has gone frees its slot
        within a fraction of a second.
      security: [{bearer: []}, {}]
      parameters:
        - name: Last-Event-ID
          in: header
          required: false
          description: The id of the last event received; the stream resumes after it.
          schema: {type: string}
      responses:
        "200":
          description: The event stream (until the session is deleted or the daemon stops).
          content:
            text/event-stream:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetSessionEvents
      tags: [sessions]
      summary: The GET's status and headers, without the body.
      security: [{bearer: []}, {}]
      parameters:
        - name: Last-Event-ID
          in: header
          required: false
          description: The id of the last event received; the stream resumes after it.
          schema: {type: string}
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles:
    get:
      operationId: listEnsembles
      tags: [ensembles]
      summary: The caller's ensembles, in creation order.
      responses:
        "200":
          description: The ensembles.
          content:
            application/json:
              schema:
                type: object
                required: [ensembles]
                additionalProperties: false
                properties:
                  ensembles:
                    type: array
                    items: {$ref: "#/components/schemas/Ensemble"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headListEnsembles
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    post:
      operationId: createEnsemble
      tags: [ensembles]
      summary: Queue an ensemble of replicas; answers 202 at once, poll the ensemble.
      description: |
        Ensembles run one at a time, first come first run, on --ensemble-threads threads; each
        counts against the same session limits and memory budget as a session. Replica r runs
        with seed ens_replica_seed(seed, r); the result is the mean and standard error over the
        replicas at each time.

        With "where": "cluster" (or past --cluster-threshold) the ensemble starts at once as
        foam-ensemble through the administrator's --cluster-launcher with "ranks" ranks,
        counted against --max-cluster-ensembles (503) and --max-cluster-ensembles-per-user
        (429) besides the session limits; it is followed, cancelled and deleted like a local
        one, and its result has the same bytes as a local run of the same spec.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/CreateEnsemble"}
      responses:
        "202":
          description: Queued.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Ensemble"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}:
    parameters:
      - {$ref: "#/components/parameters/EnsembleId"}
    get:
      operationId: getEnsemble
      tags: [ensembles]
      summary: One ensemble's state and progress.
      responses:
        "200":
          description: The ensemble.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Ensemble"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetEnsemble
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    delete:
      operationId: deleteEnsemble
      tags: [ensembles]
      summary: Delete an ensemble (a queued or running one is cancelled).
      responses:
        "204": {description: Deleted.}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}/result:
    parameters:
      - {$ref: "#/components/parameters/EnsembleId"}
      - {$ref: "#/components/parameters/Format"}
    get:
      operationId: getEnsembleResult
      tags: [ensembles]
      summary: The result of a done ensemble, as JSON or CSV (`?format=csv` or `Accept text/csv`).
      responses:
        "200":
          description: "JSON: mean and se columns (and every replica's with paths), with provenance. CSV: time, then QUANTITY_mean,QUANTITY_se per quantity, one row per time."
          content:
            application/json:
              schema: {$ref: "#/components/schemas/EnsembleResult"}
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetEnsembleResult
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}/plot.svg:
    parameters:
      - {$ref: "#/components/parameters/EnsembleId"}
      - {$ref: "#/components/parameters/PlotQuantity"}
      - {$ref: "#/components/parameters/PlotAgainst"}
      - {$ref: "#/components/parameters/PlotSides"}
      - {$ref: "#/components/parameters/PlotTimes"}
      - {$ref: "#/components/parameters/PlotPaths"}
      - {$ref: "#/components/parameters/PlotWith"}
    get:
      operationId: getEnsemblePlotSVG
      tags: [ensembles]
      summary: A plot of a done ensemble's result (SVG)
      description: >-
        Drawn off the HTTP workers; it holds one of max-renders slots until sent and its bytes
        count against memory-budget. 422 invalid-plot names what the numbers do not hold (an
        unknown parameter or quantity, n outside 3..K, a time not recorded).
      responses:
        "200":
          description: "The plot: one 640 x 360 chart; every line carries the numbers it draws (data-x, data-y, data-se) and the plot area its scale (data-x0, data-x1, data-y0, data-y1, data-left, data-top, data-width, data-height)."
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetEnsemblePlotSVG
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}/plot.csv:
    parameters:
      - {$ref: "#/components/parameters/EnsembleId"}
      - {$ref: "#/components/parameters/PlotQuantity"}
      - {$ref: "#/components/parameters/PlotAgainst"}
      - {$ref: "#/components/parameters/PlotSides"}
      - {$ref: "#/components/parameters/PlotTimes"}
      - {$ref: "#/components/parameters/PlotPaths"}
      - {$ref: "#/components/parameters/PlotWith"}
    get:
      operationId: getEnsemblePlotCSV
      tags: [ensembles]
      summary: A plot of a done ensemble's result (CSV of the plotted numbers)
      description: >-
        Drawn off the HTTP workers; it holds one of max-renders slots until sent and its bytes
        count against memory-budget. 422 invalid-plot names what the numbers do not hold (an
        unknown parameter or quantity, n outside 3..K, a time not recorded).
      responses:
        "200":
          description: "The numbers the plot draws: group,key,role,replica,x,y,se, one row per point (role mean, path or value; replica for a path; se for a mean with a band)."
          content:
            text/csv:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetEnsemblePlotCSV
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}/cancel:
    parameters:
      - {$ref: "#/components/parameters/EnsembleId"}
    post:
      operationId: cancelEnsemble
      tags: [ensembles]
      summary: Cancel a queued or running ensemble (no effect once it ended); answers its state.
      requestBody:
        required: false
        description: None, or an empty object; malformed JSON is 400, a field 422 (nothing is cancelled then).
        content:
          application/json:
            schema: {type: object, maxProperties: 0}
      responses:
        "202":
          description: The ensemble; a running one becomes cancelled at its replicas' next recording time.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Ensemble"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "422": {$ref: "#/components/responses/UnprocessableContent"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /:
    get:
      operationId: getDashboard
      tags: [dashboard]
      summary: The dashboard page (built into the binary; it uses this API and nothing else).
      description: >-
        Sent as Cache-Control no-cache with an ETag; its scripts and styles are named by content
        hash under /ui/. No token is needed: the page holds no data, and its API calls carry the
        token the user enters.
      security: []
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "200":
          description: The page, no-cache with an ETag.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
          content:
            text/html:
              schema: {type: string}
        "304": {description: The page is unchanged (If-None-Match matched its ETag).}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetDashboard
      tags: [dashboard]
      summary: The GET's status and headers, without the body.
      security: []
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "200": {description: "As GET's 200, without the body."}
        "304": {description: "As GET's 304, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /ui/{asset}:
    parameters:
      - name: asset
        in: path
        required: true
        description: NAME.HASH.EXT as the page names it (HASH, 12 hex digits of its SHA-256).
        example: app.0123456789ab.css
        schema: {type: string, minLength: 1}
    get:
      operationId: getDashboardAsset
      tags: [dashboard]
      summary: A script or style of the dashboard, immutable under its hashed name.
      security: []
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "200":
          description: The asset, cached for a year.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
          content:
            text/javascript:
              schema: {type: string}
            text/css:
              schema: {type: string}
        "304": {description: The asset is unchanged (If-None-Match matched its ETag).}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetDashboardAsset
      tags: [dashboard]
      summary: The GET's status and headers, without the body.
      security: []
      parameters:
        - {$ref: "#/components/parameters/IfNoneMatch"}
      responses:
        "200": {description: "As GET's 200, without the body."}
        "304": {description: "As GET's 304, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
  /v1/ensembles/{id}/events:
    parameters:
      - name: id
        in: path
        required: true
        description: The id POST /v1/ensembles answered.
        example: e0123456789abcdef
        schema: {type: string, minLength: 1}
    get:
      operationId: getEnsembleEvents
      tags: [ensembles]
      summary: Live progress of the ensemble as Server-Sent Events.
      description: >-
        A text/event-stream with an id on every event and a JSON data line: "progress" after
        each replica (the ensemble's state, as GET /v1/ensembles/{id} but without provenance:
        replicas_done, eta_seconds, ...), "end" with the final state (with provenance), then
        "closed", and the stream ends. A
        stream opened without Last-Event-ID starts from the oldest event kept (--event-ring);
        with it, after that event; a client further behind gets a "reset" event.
      security: [{bearer: []}, {}]
      parameters:
        - name: Last-Event-ID
          in: header
          required: false
          description: The id of the last event received; the stream resumes after it.
          schema: {type: string}
      responses:
        "200":
          description: The event stream (until the run has ended, it is deleted or the daemon stops).
          content:
            text/event-stream:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
    head:
      operationId: headGetEnsembleEvents
      tags: [ensembles]
      summary: The GET's status and headers, without the body.
      security: [{bearer: []}, {}]
      parameters:
        - name: Last-Event-ID
          in: header
          required: false
          description: The id of the last event received; the stream resumes after it.
          schema: {type: string}
      responses:
        "200": {description: "As GET's 200, without the body."}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "413": {$ref: "#/components/responses/ContentTooLarge"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "421": {$ref: "#/components/responses/MisdirectedRequest"}
        "429": {$ref: "#/components/responses/TooManyRequests"}
        "503": {$ref: "#/components/responses/ServiceUnavailable"}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: A token from the daemon's --tokens file ("token user" lines). Without --tokens no token is needed.
  parameters:
    SessionId:
      name: id
      in: path
      required: true
      description: The id a create answered.
      example: s0123456789ab
      schema: {type: string, minLength: 1}
    EnsembleId:
      name: id
      in: path
      required: true
      description: The id an ensemble create answered.
      example: e0123456789abcdef
      schema: {type: string, minLength: 1}
    Format:
      name: format
      in: query
      required: false
      example: csv
      description: "json (the default) or csv; without it, an Accept header naming text/csv asks for CSV (400 invalid-parameter for anything else)."
      schema: {type: string, enum: [json, csv]}
    PlotQuantity:
      name: quantity
      in: query
      required: false
      description: "p (fraction of cells with n sides, the default), u (n-gons per initial cell), gel_fraction or cells."
      schema: {type: string}
    PlotAgainst:
      name: against
      in: query
      required: false
      description: "t (the default: each quantity against time) or n (p or u over side numbers, one line per time)."
      schema: {type: string}
    PlotSides:
      name: n
      in: query
      required: false
      description: "Side numbers drawn, within the recorded 3..K: 3-8, 3,4,6 (default 3..min(8, K))."
      schema: {type: string}
    PlotTimes:
      name: times
      in: query
      required: false
      description: "For against=n: recorded times, comma-separated (default eight spread over the recording)."
      schema: {type: string}
    PlotPaths:
      name: paths
      in: query
      required: false
      description: "true (the default): single replicas drawn faint where the ensemble recorded them; false: means only."
      schema: {type: string}
    PlotWith:
      name: with
      in: query
      required: false
      description: Another done ensemble of yours, drawn dashed over this one (the paper's network against mean-field).
      schema: {type: string}
    IfNoneMatch:
      name: If-None-Match
      in: header
      required: false
      description: An ETag from an earlier answer; 304 if it still matches.
      schema: {type: string}
  headers:
    ETag:
      description: The content's hash, quoted.
      schema: {type: string}
  responses:
    BadRequest:
      description: Malformed JSON, a NUL in the path or a header, or a query parameter out of its choices (invalid-parameter).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Unauthorized:
      description: A token is needed (--tokens) and was missing or unknown.
      headers:
        WWW-Authenticate:
          description: Bearer realm="foamd".
          schema: {type: string}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    NotFound:
      description: No such session or ensemble for this user, no series recorded (no-series), or no such dashboard asset (unknown-asset), route or problem page.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    MethodNotAllowed:
      description: The path exists but not with this method.
      headers:
        Allow:
          description: The methods the path accepts.
          schema: {type: string}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Conflict:
      description: The session is busy with another step (or recording cannot start mid-step, or it started another recording while its series was being built), or the ensemble is not done (not-done).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    ContentTooLarge:
      description: The body (on any route) exceeds --max-body-bytes, or an ensemble's replicas, times or replicas x times exceed --max-ensemble-replicas, -times or -points (limit-exceeded).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnsupportedMediaType:
      description: A body was sent (on any route) with a Content-Type other than application/json.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    MisdirectedRequest:
      description: The Host header names no address this daemon serves (see --allow-host).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    UnprocessableContent:
      description: Valid JSON with a field that is unknown, of the wrong type or out of range; or a plot asking for what the numbers do not hold (invalid-plot).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    TooManyRequests:
      description: A per-user limit is reached (--max-sessions-per-user, sessions and ensembles together; --max-event-streams-per-user on the event routes).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    InternalServerError:
      description: A bug; the detail says where.
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    ServiceUnavailable:
      description: A server-wide limit (sessions, memory budget, operations) is reached, memory ran out (on any route, the request's body or the answer could not be held), a step failed, or (--data-dir) a create, step or delete could not be stored (storage-full, storage-failed; nothing changed).
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    ProblemSlug:
      type: string
      description: The problem types foamd sends; each has a page at /v1/problems/{slug}.
      enum:
        - malformed-json
        - invalid-field
        - invalid-plot
        - out-of-range
        - unknown-model
        - unknown-preset
        - unknown-session
        - unknown-ensemble
        - unknown-asset
        - no-series
        - invalid-parameter
        - not-done
        - storage-full
        - storage-failed
        - not-found
        - method-not-allowed
        - unauthorized
        - session-busy
        - no-geometry
        - no-cluster
        - body-too-large
        - unsupported-media-type
        - bad-request
        - misdirected-request
        - limit-exceeded
        - out-of-memory
        - step-failed
        - internal
    Problem:
      type: object
      required: [type, title, status, detail]
      additionalProperties: false
      properties:
        type:
          type: string
          pattern: "^/v1/problems/[a-z-]+$"
          description: /v1/problems/{slug}, one of ProblemSlug.
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
    Health:
      type: object
      required: [status, version, versions]
      additionalProperties: false
      properties:
        status:
          type: string
          enum: [ok, degraded]
          description: "degraded: serving, but the store no longer acknowledges writes (see store)."
        version: {type: string, description: foamd's version}
        store:
          type: object
          description: "With --data-dir: failed once the store's files were removed or replaced under the daemon (every write is then answered 503 storage-failed until a restart)."
          required: [state]
          additionalProperties: false
          properties:
            state: {type: string, enum: [ok, failed]}
            detail: {type: string}
        versions:
          type: object
          description: The libraries foamd runs with (as loaded, not as built).
          required: [gsl, libmicrohttpd, jansson]
          additionalProperties: false
          properties:
            gsl: {type: string}
            libmicrohttpd: {type: string}
            jansson: {type: string}
    Histogram:
      type: object
      required: [ruptures, time, cells, initial_cells, counts, fractions]
      additionalProperties: false
      properties:
        ruptures: {type: integer, minimum: 0}
        time: {type: number, minimum: 0}
        cells: {type: number, minimum: 0}
        initial_cells: {type: integer, minimum: 1}
        counts:
          $ref: "#/components/schemas/SideMap"
          description: "side number (as a string) -> count: an integer for the stochastic models, a real for kinetic"
        fractions:
          $ref: "#/components/schemas/SideMap"
          description: side number -> count / cells
    SideMap:
      type: object
      description: "Keys are side numbers (3, 4, ...), values nonnegative."
      propertyNames: {pattern: "^[0-9]+$"}
      additionalProperties: {type: number, minimum: 0}
    Gel:
      type: object
      required: [ruptures, time, gel_fraction, max_sides, total_sides]
      additionalProperties: false
      properties:
        ruptures: {type: integer, minimum: 0}
        time: {type: number, minimum: 0}
        gel_fraction: {type: number, minimum: 0, maximum: 1}
        max_sides: {type: number, minimum: 0}
        total_sides: {type: number, minimum: 0}
    StepRequest:
      description: "Exactly one of ruptures, until_time, time (each branch forbids the other two), and wait."
      oneOf:
        - type: object
          required: [ruptures]
          additionalProperties: false
          properties:
            ruptures: {type: integer, minimum: 0, maximum: 9223372036854775807, description: at most this many ruptures}
            until_time: false
            time: false
            wait: {$ref: "#/components/schemas/StepWait"}
        - type: object
          required: [until_time]
          additionalProperties: false
          properties:
            ruptures: false
            until_time: {type: number, minimum: 0, maximum: 1.0e9, description: advance until t reaches this}
            time: false
            wait: {$ref: "#/components/schemas/StepWait"}
        - type: object
          required: [time]
          additionalProperties: false
          properties:
            ruptures: false
            until_time: false
            time: {type: number, minimum: 0, maximum: 1.0e9, description: advance t by this much}
            wait: {$ref: "#/components/schemas/StepWait"}
    StepWait:
      type: boolean
      description: "false answers 202 at once (default true: the answer comes when the step ends)"
    StopReason:
      type: string
      description: "done: all ruptures performed; time: the time target reached; absorbed: no rupture possible; numeric: the model cannot continue (see diagnostics); cancelled; failed (operation.error says why)."
      enum: [done, time, absorbed, numeric, cancelled, failed]
    Operation:
      type: object
      required: [state, ruptures_done, target_ruptures, until_time, elapsed_seconds, eta_seconds]
      additionalProperties: false
      properties:
        state: {type: string, enum: [running, done, cancelled, failed]}
        ruptures_done: {type: integer, minimum: 0}
        target_ruptures: {type: [integer, "null"]}
        until_time: {type: [number, "null"]}
        elapsed_seconds: {type: number, minimum: 0}
        eta_seconds: {type: [number, "null"]}
        stop: {$ref: "#/components/schemas/StopReason"}
        error: {type: string}
        problem:
          type: string
          enum: [step-failed, storage-full, storage-failed]
          description: "When failed: the problem type a waiting step is answered with (503). A step whose end the store could not record is undone: the session shows the stored state."
    Provenance:
      type: object
      description: "What reproduces this result on the same foamd and model versions: a session - create one from spec with seed set to the seed reported, then step it the same way; an ensemble - create one from spec with that seed."
      required: [foamd_version, model, model_version, seed, spec, spec_sha256]
      additionalProperties: false
      properties:
        foamd_version: {type: string}
        model: {type: string}
        model_version: {type: string}
        seed: {type: integer, minimum: 0}
        spec:
          type: object
          additionalProperties: true
          description: "Free-form: the create request (session or ensemble) exactly as received, except that an option of type foam is a FoamRef to it (the foam itself is in GET /v1/sessions/{id}?include=foam, and in an ensemble's result); the seed used is beside it (chosen by the daemon when the spec has none)."
        spec_sha256:
          type: string
          pattern: "^[0-9a-f]{64}$"
          description: SHA-256 of the spec's canonical JSON (sorted keys, compact).
    SessionBase:
      description: "What every session has; a model's session (MeanfieldSession, ...) adds model, options and diagnostics."
      type: object
      required: [id, preset, seed, initial_cells, cells, ruptures, time, absorbed, total_sides, max_sides, gel_fraction, memory_bytes, busy, operation, provenance]
      properties:
        id: {type: string}
        preset: {type: string}
        seed: {type: integer, minimum: 0}
        initial_cells: {type: integer, minimum: 1}
        cells: {type: number, minimum: 0}
        ruptures: {type: integer, minimum: 0}
        time: {type: number, minimum: 0, description: ruptures / initial_cells}
        absorbed: {type: boolean}
        total_sides: {type: number, minimum: 0}
        max_sides: {type: number, minimum: 0}
        gel_fraction: {type: number, minimum: 0, maximum: 1}
        memory_bytes: {type: integer, minimum: 0}
        busy: {type: boolean}
        operation:
          oneOf:
            - type: "null"
            - $ref: "#/components/schemas/Operation"
        provenance: {$ref: "#/components/schemas/Provenance"}
        performed: {type: integer, minimum: 0}
        stop: {$ref: "#/components/schemas/StopReason"}
        cancelled: {type: boolean}
    Cells:
      type: integer
      minimum: 1
      description: "N (per replica in an ensemble); limited by --max-cells-MODEL; implied by the histogram for preset custom and by the foam for preset import (then, if sent, it must equal the foam's cells)"
    Seed:
      type: integer
      minimum: 0
      maximum: 4294967294
      description: "chosen by the daemon and reported when absent; in an ensemble the base seed, replica r running with ens_replica_seed(seed, r)"
    Replicas:
      type: integer
      minimum: 1
      description: "default 1; limited by --max-ensemble-replicas; 1 for a deterministic model"
    SidesK:
      type: integer
      minimum: 3
      maximum: 1000
      description: "the largest side number reported (default 12)"
    Paths:
      type: boolean
      description: "true: the JSON result also holds every replica's values (default false)"
    Where:
      type: string
      enum: [local, cluster]
      description: >-
        local: the daemon's own --ensemble-threads; cluster: foam-ensemble through the
        administrator's --cluster-launcher (422 no-cluster when none is set). Absent: local, or
        cluster when replicas x cells exceeds --cluster-threshold (when that is set). Not part of
        the spec: the provenance and the result's bytes are the same either way.
    Ranks:
      type: integer
      minimum: 1
      description: "ranks of a cluster ensemble (only with where = cluster; default --cluster-ranks; at most --max-cluster-ranks, 422 out-of-range above)"
    StepDone:
      type: object
      description: What a step call did, beside the session.
      required: [performed, stop]
      properties:
        performed: {type: integer, minimum: 0, description: ruptures done by this call (fewer than asked only if the chain absorbed or a time target was reached)}
        stop: {$ref: "#/components/schemas/StopReason"}
    CancelDone:
      type: object
      description: What a cancel did, beside the session.
      required: [cancelled]
      properties:
        cancelled: {type: boolean, description: whether a step was running}
    # ---- generated by tests/contract/model_schemas.js from GET /v1/models: do not edit ----
    ModelName:
      type: string
      description: "The models (GET /v1/models)."
      enum: [meanfield, kinetic, network]
    MeanfieldOptions:
      type: object
      description: "The options a meanfield session was created with (as sent; an option absent takes its default)."
      additionalProperties: false
      properties:
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial counts, side number -> integer count (side numbers 3..100000000000000)"}
    MeanfieldCreateSession:
      type: object
      description: "A meanfield session: its preset, size, seed, a recording, and its options."
      required: [model, preset]
      additionalProperties: false
      properties:
        model: {type: string, const: meanfield}
        preset: {type: string, enum: [hex, voronoi, custom]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        record: {$ref: "#/components/schemas/RecordRequest"}
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial counts, side number -> integer count (side numbers 3..100000000000000)"}
    MeanfieldCreateEnsemble:
      type: object
      description: "An ensemble of meanfield replicas: a session's model part plus the ensemble's fields."
      required: [model, preset, times]
      additionalProperties: false
      properties:
        model: {type: string, const: meanfield}
        preset: {type: string, enum: [hex, voronoi, custom]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        replicas: {$ref: "#/components/schemas/Replicas"}
        times: {$ref: "#/components/schemas/Times"}
        K: {$ref: "#/components/schemas/SidesK"}
        paths: {$ref: "#/components/schemas/Paths"}
        statistics: {$ref: "#/components/schemas/RecordedStatistics"}
        where: {$ref: "#/components/schemas/Where"}
        ranks: {$ref: "#/components/schemas/Ranks"}
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial counts, side number -> integer count (side numbers 3..100000000000000)"}
    MeanfieldSession:
      description: "A meanfield session."
      allOf:
        - {$ref: "#/components/schemas/SessionBase"}
        - {type: object, required: [model, options, diagnostics], properties: {model: {type: string, const: meanfield}, options: {$ref: "#/components/schemas/MeanfieldOptions"}, diagnostics: {$ref: "#/components/schemas/MeanfieldDiagnostics"}}}
      unevaluatedProperties: false
    MeanfieldStepResult:
      allOf:
        - {$ref: "#/components/schemas/MeanfieldSession"}
        - {$ref: "#/components/schemas/StepDone"}
    MeanfieldCancelResult:
      allOf:
        - {$ref: "#/components/schemas/MeanfieldSession"}
        - {$ref: "#/components/schemas/CancelDone"}
    KineticOptions:
      type: object
      description: "The options a kinetic session was created with (as sent; an option absent takes its default)."
      additionalProperties: false
      properties:
        equations: {type: string, enum: [gel, paper], description: "gel: docs/models.md §5, the gel is one cell in the draws; paper: Sec. 4, mass above n_max lost (default gel)"}
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial side number -> density (normalised to sum 1) (side numbers 3..1048576)"}
        stepper: {type: string, enum: [rk8pd, rkf45, rkck, msadams, msbdf, bsimp, cvode], description: "GSL odeiv2 stepper (msbdf and bsimp: dense analytic Jacobian, n_max <= 1024), or cvode: SUNDIALS BDF, Newton-Krylov with the Jacobian-vector product by FFT (any n_max) (default cvode)"}
        rtol: {type: number, minimum: 1e-14, maximum: 0.1, description: "relative tolerance per step (default 1e-8)"}
        atol: {type: number, minimum: 1e-16, maximum: 1, description: "absolute tolerance per step (densities; cvode: on the side densities n u_n / 3) (default 1e-12)"}
        n_max: {type: integer, minimum: 0, maximum: 1048576, description: "truncation; 0 = automatic: doubled while the side mass above n_max/2 exceeds the tolerance (cvode with window: n_max_cap, integrated over the window) (default 0)"}
        n_max_cap: {type: integer, minimum: 16, maximum: 1048576, description: "largest automatic n_max (at most 1024 for implicit steppers) (default 4096)"}
        window: {type: boolean, description: "cvode: integrate n up to where the densities fall below their atol (doubled and halved as the tail moves, up to n_max or n_max_cap; diagnostic n_active), not all n_max; false also keeps CVODE's Newton coefficient 0.1 (the window's is 0.005) (default true)"}
        convolution: {type: string, enum: [auto, direct, fft], description: "creation term: direct sum, FFT, or auto (FFT from n_max = 130) (default auto)"}
        max_steps: {type: integer, minimum: 1, maximum: 1000000000, description: "solver steps allowed per step request (then it stops, resumable) (default 20000)"}
        sites: {type: integer, minimum: 0, maximum: 100000000, description: "voronoi preset: 0 = the Poisson-Voronoi n-gon law of the infinite plane (Monte Carlo over 2e9 torus cells, standard error <= 1.1e-5); N = the n-gon frequencies of one diagram of N sites drawn from the seed and clipped to the square, as meanfield's voronoi start (default 0)"}
    KineticCreateSession:
      type: object
      description: "A kinetic session: its preset, size, seed, a recording, and its options."
      required: [model, preset]
      additionalProperties: false
      properties:
        model: {type: string, const: kinetic}
        preset: {type: string, enum: [hex, voronoi, custom]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        record: {$ref: "#/components/schemas/RecordRequest"}
        equations: {type: string, enum: [gel, paper], description: "gel: docs/models.md §5, the gel is one cell in the draws; paper: Sec. 4, mass above n_max lost (default gel)"}
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial side number -> density (normalised to sum 1) (side numbers 3..1048576)"}
        stepper: {type: string, enum: [rk8pd, rkf45, rkck, msadams, msbdf, bsimp, cvode], description: "GSL odeiv2 stepper (msbdf and bsimp: dense analytic Jacobian, n_max <= 1024), or cvode: SUNDIALS BDF, Newton-Krylov with the Jacobian-vector product by FFT (any n_max) (default cvode)"}
        rtol: {type: number, minimum: 1e-14, maximum: 0.1, description: "relative tolerance per step (default 1e-8)"}
        atol: {type: number, minimum: 1e-16, maximum: 1, description: "absolute tolerance per step (densities; cvode: on the side densities n u_n / 3) (default 1e-12)"}
        n_max: {type: integer, minimum: 0, maximum: 1048576, description: "truncation; 0 = automatic: doubled while the side mass above n_max/2 exceeds the tolerance (cvode with window: n_max_cap, integrated over the window) (default 0)"}
        n_max_cap: {type: integer, minimum: 16, maximum: 1048576, description: "largest automatic n_max (at most 1024 for implicit steppers) (default 4096)"}
        window: {type: boolean, description: "cvode: integrate n up to where the densities fall below their atol (doubled and halved as the tail moves, up to n_max or n_max_cap; diagnostic n_active), not all n_max; false also keeps CVODE's Newton coefficient 0.1 (the window's is 0.005) (default true)"}
        convolution: {type: string, enum: [auto, direct, fft], description: "creation term: direct sum, FFT, or auto (FFT from n_max = 130) (default auto)"}
        max_steps: {type: integer, minimum: 1, maximum: 1000000000, description: "solver steps allowed per step request (then it stops, resumable) (default 20000)"}
        sites: {type: integer, minimum: 0, maximum: 100000000, description: "voronoi preset: 0 = the Poisson-Voronoi n-gon law of the infinite plane (Monte Carlo over 2e9 torus cells, standard error <= 1.1e-5); N = the n-gon frequencies of one diagram of N sites drawn from the seed and clipped to the square, as meanfield's voronoi start (default 0)"}
    KineticCreateEnsemble:
      type: object
      description: "An ensemble of kinetic replicas: a session's model part plus the ensemble's fields."
      required: [model, preset, times]
      additionalProperties: false
      properties:
        model: {type: string, const: kinetic}
        preset: {type: string, enum: [hex, voronoi, custom]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        replicas: {$ref: "#/components/schemas/Replicas"}
        times: {$ref: "#/components/schemas/Times"}
        K: {$ref: "#/components/schemas/SidesK"}
        paths: {$ref: "#/components/schemas/Paths"}
        statistics: {$ref: "#/components/schemas/RecordedStatistics"}
        where: {$ref: "#/components/schemas/Where"}
        ranks: {$ref: "#/components/schemas/Ranks"}
        equations: {type: string, enum: [gel, paper], description: "gel: docs/models.md §5, the gel is one cell in the draws; paper: Sec. 4, mass above n_max lost (default gel)"}
        histogram: {type: object, minProperties: 1, propertyNames: {pattern: "^[0-9]+$"}, additionalProperties: {type: number, minimum: 0}, description: "preset custom: initial side number -> density (normalised to sum 1) (side numbers 3..1048576)"}
        stepper: {type: string, enum: [rk8pd, rkf45, rkck, msadams, msbdf, bsimp, cvode], description: "GSL odeiv2 stepper (msbdf and bsimp: dense analytic Jacobian, n_max <= 1024), or cvode: SUNDIALS BDF, Newton-Krylov with the Jacobian-vector product by FFT (any n_max) (default cvode)"}
        rtol: {type: number, minimum: 1e-14, maximum: 0.1, description: "relative tolerance per step (default 1e-8)"}
        atol: {type: number, minimum: 1e-16, maximum: 1, description: "absolute tolerance per step (densities; cvode: on the side densities n u_n / 3) (default 1e-12)"}
        n_max: {type: integer, minimum: 0, maximum: 1048576, description: "truncation; 0 = automatic: doubled while the side mass above n_max/2 exceeds the tolerance (cvode with window: n_max_cap, integrated over the window) (default 0)"}
        n_max_cap: {type: integer, minimum: 16, maximum: 1048576, description: "largest automatic n_max (at most 1024 for implicit steppers) (default 4096)"}
        window: {type: boolean, description: "cvode: integrate n up to where the densities fall below their atol (doubled and halved as the tail moves, up to n_max or n_max_cap; diagnostic n_active), not all n_max; false also keeps CVODE's Newton coefficient 0.1 (the window's is 0.005) (default true)"}
        convolution: {type: string, enum: [auto, direct, fft], description: "creation term: direct sum, FFT, or auto (FFT from n_max = 130) (default auto)"}
        max_steps: {type: integer, minimum: 1, maximum: 1000000000, description: "solver steps allowed per step request (then it stops, resumable) (default 20000)"}
        sites: {type: integer, minimum: 0, maximum: 100000000, description: "voronoi preset: 0 = the Poisson-Voronoi n-gon law of the infinite plane (Monte Carlo over 2e9 torus cells, standard error <= 1.1e-5); N = the n-gon frequencies of one diagram of N sites drawn from the seed and clipped to the square, as meanfield's voronoi start (default 0)"}
    KineticSession:
      description: "A kinetic session."
      allOf:
        - {$ref: "#/components/schemas/SessionBase"}
        - {type: object, required: [model, options, diagnostics], properties: {model: {type: string, const: kinetic}, options: {$ref: "#/components/schemas/KineticOptions"}, diagnostics: {$ref: "#/components/schemas/KineticDiagnostics"}}}
      unevaluatedProperties: false
    KineticStepResult:
      allOf:
        - {$ref: "#/components/schemas/KineticSession"}
        - {$ref: "#/components/schemas/StepDone"}
    KineticCancelResult:
      allOf:
        - {$ref: "#/components/schemas/KineticSession"}
        - {$ref: "#/components/schemas/CancelDone"}
    NetworkOptions:
      type: object
      description: "The options a network session was created with (as sent; an option absent takes its default)."
      additionalProperties: false
      properties:
        domain: {type: string, enum: [square, torus], description: "square (walls never rupture) or torus (periodic) (default square)"}
        geometry: {type: boolean, description: "keep vertex coordinates through ruptures (snapshot.svg, lengths, areas) (default false)"}
        lloyd: {type: integer, minimum: 0, maximum: 100, description: "voronoi preset: Lloyd iterations (sites to their cells' centroids; mu2 falls from 1.78 toward 0), each costing one more diagram (default 0)"}
        selection: {type: string, enum: [uniform, length], description: "which rupturable edge breaks: uniform, or length (probability proportional to the edge's current length; needs geometry) (default uniform)"}
        rules: {type: string, enum: [typical, relaxed], description: "which edges may rupture: typical (the paper's rupturable edges) or relaxed (also the atypical reactions of its appendix: isthmus, halo, isthmus neighbours, at walls too; islands stay inside their cell; without geometry) (default typical)"}
        relax_every: {type: integer, minimum: 0, maximum: 1099511627776, description: "with geometry: relax the vertex positions after every this many ruptures (0: never) (default 0)"}
        relax_sweeps: {type: integer, minimum: 1, maximum: 1000, description: "with relax_every: spring (Tutte) sweeps per relaxation, O(cells) each (default 3)"}
        foam: {oneOf: [{$ref: "#/components/schemas/ImportedFoam"}, {$ref: "#/components/schemas/FoamRef"}], description: "import preset (square domain): a measured foam, {\"vertices\": [[x, y], ...], \"cells\": [[i, j, k, ...], ...], \"walls\": [i, ...] (optional)}; the vertices' bounding box (a square or a rectangle) is the domain, its sides the walls (the listed vertices, or those on the box) (1..1000000 cells)"}
    NetworkCreateSession:
      type: object
      description: "A network session: its preset, size, seed, a recording, and its options."
      required: [model, preset]
      additionalProperties: false
      properties:
        model: {type: string, const: network}
        preset: {type: string, enum: [voronoi, hex, "4.8.8", "4.6.12", "3.12.12", import]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        record: {$ref: "#/components/schemas/RecordRequest"}
        domain: {type: string, enum: [square, torus], description: "square (walls never rupture) or torus (periodic) (default square)"}
        geometry: {type: boolean, description: "keep vertex coordinates through ruptures (snapshot.svg, lengths, areas) (default false)"}
        lloyd: {type: integer, minimum: 0, maximum: 100, description: "voronoi preset: Lloyd iterations (sites to their cells' centroids; mu2 falls from 1.78 toward 0), each costing one more diagram (default 0)"}
        selection: {type: string, enum: [uniform, length], description: "which rupturable edge breaks: uniform, or length (probability proportional to the edge's current length; needs geometry) (default uniform)"}
        rules: {type: string, enum: [typical, relaxed], description: "which edges may rupture: typical (the paper's rupturable edges) or relaxed (also the atypical reactions of its appendix: isthmus, halo, isthmus neighbours, at walls too; islands stay inside their cell; without geometry) (default typical)"}
        relax_every: {type: integer, minimum: 0, maximum: 1099511627776, description: "with geometry: relax the vertex positions after every this many ruptures (0: never) (default 0)"}
        relax_sweeps: {type: integer, minimum: 1, maximum: 1000, description: "with relax_every: spring (Tutte) sweeps per relaxation, O(cells) each (default 3)"}
        foam: {$ref: "#/components/schemas/ImportedFoam", description: "import preset (square domain): a measured foam, {\"vertices\": [[x, y], ...], \"cells\": [[i, j, k, ...], ...], \"walls\": [i, ...] (optional)}; the vertices' bounding box (a square or a rectangle) is the domain, its sides the walls (the listed vertices, or those on the box) (1..1000000 cells)"}
    NetworkCreateEnsemble:
      type: object
      description: "An ensemble of network replicas: a session's model part plus the ensemble's fields."
      required: [model, preset, times]
      additionalProperties: false
      properties:
        model: {type: string, const: network}
        preset: {type: string, enum: [voronoi, hex, "4.8.8", "4.6.12", "3.12.12", import]}
        cells: {$ref: "#/components/schemas/Cells"}
        seed: {$ref: "#/components/schemas/Seed"}
        replicas: {$ref: "#/components/schemas/Replicas"}
        times: {$ref: "#/components/schemas/Times"}
        K: {$ref: "#/components/schemas/SidesK"}
        paths: {$ref: "#/components/schemas/Paths"}
        statistics: {$ref: "#/components/schemas/RecordedStatistics"}
        where: {$ref: "#/components/schemas/Where"}
        ranks: {$ref: "#/components/schemas/Ranks"}
        domain: {type: string, enum: [square, torus], description: "square (walls never rupture) or torus (periodic) (default square)"}
        geometry: {type: boolean, description: "keep vertex coordinates through ruptures (snapshot.svg, lengths, areas) (default false)"}
        lloyd: {type: integer, minimum: 0, maximum: 100, description: "voronoi preset: Lloyd iterations (sites to their cells' centroids; mu2 falls from 1.78 toward 0), each costing one more diagram (default 0)"}
        selection: {type: string, enum: [uniform, length], description: "which rupturable edge breaks: uniform, or length (probability proportional to the edge's current length; needs geometry) (default uniform)"}
        rules: {type: string, enum: [typical, relaxed], description: "which edges may rupture: typical (the paper's rupturable edges) or relaxed (also the atypical reactions of its appendix: isthmus, halo, isthmus neighbours, at walls too; islands stay inside their cell; without geometry) (default typical)"}
        relax_every: {type: integer, minimum: 0, maximum: 1099511627776, description: "with geometry: relax the vertex positions after every this many ruptures (0: never) (default 0)"}
        relax_sweeps: {type: integer, minimum: 1, maximum: 1000, description: "with relax_every: spring (Tutte) sweeps per relaxation, O(cells) each (default 3)"}
        foam: {$ref: "#/components/schemas/ImportedFoam", description: "import preset (square domain): a measured foam, {\"vertices\": [[x, y], ...], \"cells\": [[i, j, k, ...], ...], \"walls\": [i, ...] (optional)}; the vertices' bounding box (a square or a rectangle) is the domain, its sides the walls (the listed vertices, or those on the box) (1..1000000 cells)"}
    NetworkSession:
      description: "A network session."
      allOf:
        - {$ref: "#/components/schemas/SessionBase"}
        - {type: object, required: [model, options, diagnostics], properties: {model: {type: string, const: network}, options: {$ref: "#/components/schemas/NetworkOptions"}, diagnostics: {$ref: "#/components/schemas/NetworkDiagnostics"}}}
      unevaluatedProperties: false
    NetworkStepResult:
      allOf:
        - {$ref: "#/components/schemas/NetworkSession"}
        - {$ref: "#/components/schemas/StepDone"}
    NetworkCancelResult:
      allOf:
        - {$ref: "#/components/schemas/NetworkSession"}
        - {$ref: "#/components/schemas/CancelDone"}
    CreateSession:
      description: "A create request: its model (see GET /v1/models) says which fields it may have."
      oneOf:
        - {$ref: "#/components/schemas/MeanfieldCreateSession"}
        - {$ref: "#/components/schemas/KineticCreateSession"}
        - {$ref: "#/components/schemas/NetworkCreateSession"}
      discriminator: {propertyName: model, mapping: {meanfield: "#/components/schemas/MeanfieldCreateSession", kinetic: "#/components/schemas/KineticCreateSession", network: "#/components/schemas/NetworkCreateSession"}}
    CreateEnsemble:
      description: "An ensemble request: its model says which options it may have."
      oneOf:
        - {$ref: "#/components/schemas/MeanfieldCreateEnsemble"}
        - {$ref: "#/components/schemas/KineticCreateEnsemble"}
        - {$ref: "#/components/schemas/NetworkCreateEnsemble"}
      discriminator: {propertyName: model, mapping: {meanfield: "#/components/schemas/MeanfieldCreateEnsemble", kinetic: "#/components/schemas/KineticCreateEnsemble", network: "#/components/schemas/NetworkCreateEnsemble"}}
    Session:
      description: "A session; its model says what its options and diagnostics are."
      oneOf:
        - {$ref: "#/components/schemas/MeanfieldSession"}
        - {$ref: "#/components/schemas/KineticSession"}
        - {$ref: "#/components/schemas/NetworkSession"}
      discriminator: {propertyName: model, mapping: {meanfield: "#/components/schemas/MeanfieldSession", kinetic: "#/components/schemas/KineticSession", network: "#/components/schemas/NetworkSession"}}
    StepResult:
      description: "The session after a step, with what this call did."
      oneOf:
        - {$ref: "#/components/schemas/MeanfieldStepResult"}
        - {$ref: "#/components/schemas/KineticStepResult"}
        - {$ref: "#/components/schemas/NetworkStepResult"}
      discriminator: {propertyName: model, mapping: {meanfield: "#/components/schemas/MeanfieldStepResult", kinetic: "#/components/schemas/KineticStepResult", network: "#/components/schemas/NetworkStepResult"}}
    CancelResult:
      description: "The session after a cancel, with whether a step was running."
      oneOf:
        - {$ref: "#/components/schemas/MeanfieldCancelResult"}
        - {$ref: "#/components/schemas/KineticCancelResult"}
        - {$ref: "#/components/schemas/NetworkCancelResult"}
      discriminator: {propertyName: model, mapping: {meanfield: "#/components/schemas/MeanfieldCancelResult", kinetic: "#/components/schemas/KineticCancelResult", network: "#/components/schemas/NetworkCancelResult"}}
    # ---- end of the generated schemas ----
    MeanfieldDiagnostics:
      type: object
      description: core/meanfield.c mf_diagnostics.
      required: [distinct_sides, cells_4plus]
      additionalProperties: false
      properties:
        distinct_sides: {type: integer, minimum: 0, description: side numbers present}
        cells_4plus: {type: integer, minimum: 0, description: cells with 4 or more sides}
    NetworkDiagnostics:
      type: object
      description: core/network/network.c net_diagnostics.
      required: [domain, geometry, rupturable_edges, doubled_edge_excluded, doubled_edge_excluded_peak, doubled_edge_exclusions, reactions_interior, reactions_one_wall, reactions_two_wall, vertices, edges, relabel_per_rupture, selection, rupturable_length, relaxations, rules, reactions_halo, reactions_isthmus_neighbour, reactions_isthmus_neighbour_wall, reactions_isthmus_neighbours, reactions_isthmus, reactions_isthmus_wall, islands]
      additionalProperties: false
      properties:
        domain: {type: string, enum: [square, torus]}
        geometry: {type: boolean, description: vertex coordinates are kept (snapshot.svg works)}
        rupturable_edges: {type: integer, minimum: 0}
        doubled_edge_excluded: {type: integer, minimum: 0, description: edges excluded now because rupturing them would double an edge}
        doubled_edge_excluded_peak: {type: integer, minimum: 0}
        doubled_edge_exclusions: {type: integer, minimum: 0, description: exclusion events so far}
        reactions_interior: {type: integer, minimum: 0, description: "typical reactions C_i + C_j -> C_(i+j-4), C_k -> C_(k-1), C_l -> C_(l-1) of an edge with no endpoint on a wall"}
        reactions_one_wall: {type: integer, minimum: 0, description: typical reactions of an edge with one endpoint on a wall}
        reactions_two_wall: {type: integer, minimum: 0, description: typical reactions of an edge with both endpoints on walls}
        vertices: {type: integer, minimum: 0}
        edges: {type: integer, minimum: 0}
        relabel_per_rupture: {type: number, minimum: 0, description: "half-edges relabelled per rupture, on average"}
        selection: {type: string, enum: [uniform, length], description: how the ruptured edge is drawn}
        rupturable_length: {type: number, minimum: 0, description: "total length of the rupturable edges (0 without geometry)"}
        relaxations: {type: integer, minimum: 0, description: geometry relaxations run so far (relax_every)}
        rules: {type: string, enum: [typical, relaxed], description: "which edges may rupture (option rules): typical, or relaxed (the atypical reactions below allowed too)"}
        reactions_halo: {type: integer, minimum: 0, description: "relaxed rules: ruptures whose two vertex neighbours are one cell (a halo); it loses two sides"}
        reactions_isthmus_neighbour: {type: integer, minimum: 0, description: "relaxed rules: ruptures with one vertex neighbour equal to an edge neighbour (an incident edge is an isthmus): the merged cell has |f3| + |f4| - 5 sides"}
        reactions_isthmus_neighbour_wall: {type: integer, minimum: 0, description: "relaxed rules: as reactions_isthmus_neighbour, the other endpoint on a wall"}
        reactions_isthmus_neighbours: {type: integer, minimum: 0, description: "relaxed rules: both vertex neighbours are edge neighbours: C_i + C_j -> C_(i+j-6)"}
        reactions_isthmus: {type: integer, minimum: 0, description: "relaxed rules: the edge was an isthmus (the same cell on both sides, counted twice in its sides): the cell loses 4 sides (more if it is a vertex neighbour too) and the far side becomes an island inside it"}
        reactions_isthmus_wall: {type: integer, minimum: 0, description: "relaxed rules: as reactions_isthmus, one endpoint on a wall"}
        islands: {type: integer, minimum: 0, description: "components of the foam without the walls, each inside one cell (a second boundary loop of that cell); 0 under typical rules"}
    KineticDiagnostics:
      type: object
      description: core/kinetic.c diagnostics (the ODE solver's state and the moments of the density).
      required: [equations, stepper, convolution, status, stop_reason, t, m0, m1, m2, gel, gel_fraction, cells_lost, m0_defect, side_defect, p3, s_tilde, tail_mass, n_max, n_active, n_max_cap, rtol, atol, err_estimate, err_last_step, steps, failed_steps, rhs_evals, jac_evals, jv_evals, psolves, end_legs, end_legs_implicit, end_dense, t_gel_estimate, t_gel_uncertainty, t_gel, t_gel_error, t_loss_onset, fft_floor]
      additionalProperties: false
      properties:
        equations: {type: string, enum: [gel, paper]}
        stepper: {type: string, enum: [rk8pd, rkf45, rkck, msadams, msbdf, bsimp, cvode]}
        convolution: {type: string, enum: [direct, fft]}
        status: {type: string}
        stop_reason: {type: string}
        t: {type: number}
        m0: {type: number, description: cells per initial cell}
        m1: {type: number, description: sides per initial cell}
        m2: {type: number}
        gel: {type: number}
        gel_fraction: {type: number}
        cells_lost: {type: number}
        m0_defect: {type: number}
        side_defect: {type: number}
        p3: {type: number}
        s_tilde: {type: number}
        tail_mass: {type: number}
        n_max: {type: integer, description: "the truncation: the fixed n_max, or with cvode's window (option window) its n_max_cap; otherwise the automatic n_max reached"}
        n_active: {type: integer, description: "the equations integrated now, n <= n_active: cvode's window (doubled once a density in its top half reaches its atol, halved once all above its first quarter are below 0.3 of it); n_max otherwise"}
        n_max_cap: {type: integer}
        rtol: {type: number}
        atol: {type: number}
        err_estimate: {type: number}
        err_last_step: {type: number}
        steps: {type: integer, minimum: 0}
        failed_steps: {type: integer, minimum: 0}
        rhs_evals: {type: integer, minimum: 0}
        jac_evals: {type: integer, minimum: 0}
        jv_evals: {type: integer, minimum: 0, description: "cvode: Jacobian-vector products (one FFT cross convolution each), trajectory and end legs"}
        psolves: {type: integer, minimum: 0, description: "cvode: preconditioner solves, trajectory and end legs"}
        end_legs: {type: integer, minimum: 0, description: "integrations from the trajectory's last point to a request's end"}
        end_legs_implicit: {type: integer, minimum: 0, description: end legs that fell back to the implicit stepper}
        end_dense: {type: integer, minimum: 0, description: "cvode: request ends read off the trajectory's last step (its interpolating polynomial), so a request costs only the steps it adds; end_legs counts the request ends integrated separately"}
        t_gel_estimate: {type: number, description: "-1 until estimated"}
        t_gel_uncertainty: {type: number}
        t_gel: {type: number, description: "the m2 equation's gel time, -1 until its root is passed"}
        t_gel_error: {type: number, description: "its error bound, -1 until known"}
        t_loss_onset: {type: number}
        fft_floor: {type: number}
    FoamRef:
      type: object
      description: >-
        An imported foam as answers refer to it (a session's options unless GET
        /v1/sessions/{id}?include=foam, its provenance.spec, lists, step answers, events): the
        SHA-256 and length of its canonical JSON (compact, keys sorted, reals to 17 digits, as
        spec_sha256). The foam is kept once, in the session's options.
      required: [sha256, bytes]
      additionalProperties: false
      properties:
        sha256: {type: string, pattern: "^[0-9a-f]{64}$"}
        bytes: {type: integer, minimum: 1}
    ImportedFoam:
      type: object
      description: >-
        The value of an option of type foam (the network's "foam", preset import): vertex
        coordinates and cells as loops of vertex indices, and optionally the wall vertices. The
        domain is the vertices' bounding box, a square or a rectangle at most 16 times as long
        as it is wide (scaled to area 1: a w x h box becomes sqrt(w/h) x sqrt(h/w)). Without
        walls, the vertices within 1e-9 of the box (relative to its longer side) are its walls;
        with walls, exactly the listed vertices are, each moved onto its nearest side (a vertex
        in one cell only: its nearest corner) from within 1% of the box's longer side. At most 4
        vertices per cell the option's max allows and 1024 vertices per loop. A foam that is
        not a valid tiling is refused (422) naming the first offending cell or vertex (or walls
        entry).
      required: [vertices, cells]
      additionalProperties: false
      properties:
        vertices:
          type: array
          items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        cells:
          type: array
          minItems: 1
          items: {type: array, items: {type: integer, minimum: 0}, maxItems: 1024}
        walls:
          type: array
          minItems: 1
          description: the vertices on the walls (indices, each once; at most one per vertex)
          items: {type: integer, minimum: 0}
    ModelOption:
      type: object
      required: [name, type, doc]
      additionalProperties: false
      properties:
        name: {type: string}
        type: {type: string, enum: [integer, number, boolean, string, histogram, foam], description: "foam: an object {vertices: [[x, y], ...], cells: [[i, j, k, ...], ...]}; min and max bound its cells (see ImportedFoam)"}
        default: {type: string, description: "the default, written as text"}
        min: {type: number}
        max: {type: number}
        choices: {type: array, items: {type: string}}
        doc: {type: string}
    ModelClass:
      type: object
      required: [name, presets, options]
      additionalProperties: false
      properties:
        name: {type: string}
        presets: {type: array, items: {type: string}}
        options:
          type: array
          items: {$ref: "#/components/schemas/ModelOption"}
    Statistics:
      type: object
      description: "A real that is not finite is null; a table is an array of row objects."
      required: [id, cells]
      additionalProperties: false
      properties:
        id: {type: string}
        cells: {type: number, minimum: 0}
        mean_sides: {type: [number, "null"], description: absent without cells}
        mu2: {type: [number, "null"], description: absent without cells}
        aboav_a: {type: [number, "null"]}
        aboav_mu2: {type: [number, "null"]}
        weaire_mean_n_m: {type: [number, "null"]}
        m_uncorrelated: {type: [number, "null"]}
        neighbour_side_correlation: {type: [number, "null"]}
        lewis_slope: {type: [number, "null"]}
        lewis_intercept: {type: [number, "null"]}
        area_total: {type: [number, "null"]}
        area_gini: {type: [number, "null"]}
        cells_nonpositive_area: {type: integer, minimum: 0}
        perimeter_mean: {type: [number, "null"]}
        aboav_weaire:
          type: array
          description: one row per side number present
          items:
            type: object
            required: [n, cells, m, n_m]
            additionalProperties: false
            properties:
              n: {type: integer, minimum: 0}
              cells: {type: number, minimum: 0}
              m: {type: [number, "null"], description: mean side number of the neighbours of n-sided cells}
              n_m: {type: [number, "null"], description: n times m}
        lewis:
          type: array
          description: one row per side number present (geometry true)
          items:
            type: object
            required: [n, cells, mean_area, area_over_mean, mean_perimeter]
            additionalProperties: false
            properties:
              n: {type: integer, minimum: 0}
              cells: {type: number, minimum: 0}
              mean_area: {type: [number, "null"]}
              area_over_mean: {type: [number, "null"]}
              mean_perimeter: {type: [number, "null"]}
        perimeter_distribution:
          type: array
          description: cell perimeters in bins [lo, hi) (geometry true)
          items:
            type: object
            required: [lo, hi, cells]
            additionalProperties: false
            properties:
              lo: {type: [number, "null"]}
              hi: {type: [number, "null"]}
              cells: {type: number, minimum: 0}
    Times:
      description: "Ascending times, as a list or as {from, to, every}: from, from + every, ... up to to."
      oneOf:
        - type: array
          items: {type: number, minimum: 0}
        - type: object
          required: [from, to, every]
          additionalProperties: false
          properties:
            from: {type: number, minimum: 0}
            to: {type: number, minimum: 0}
            every: {type: number, exclusiveMinimum: 0}
    RecordedStatistics:
      type: array
      maxItems: 16
      uniqueItems: true
      description: >-
        Scalar statistics (as GET /v1/sessions/{id}/statistics reports them) recorded at every
        time too, each as a column of its name: mean_sides and mu2 for every model; network
        sessions also aboav_a, aboav_mu2, weaire_mean_n_m, m_uncorrelated,
        neighbour_side_correlation and, with geometry, lewis_slope, lewis_intercept, area_total,
        area_gini, cells_nonpositive_area, perimeter_mean. A value undefined at a time (a fit
        over one side number, areas without geometry) is null there. A name the model cannot
        record, a repeat or more than 16 names is refused (422 naming the entry).
      items:
        type: string
        enum: [mean_sides, mu2, aboav_a, aboav_mu2, weaire_mean_n_m, m_uncorrelated, neighbour_side_correlation, lewis_slope, lewis_intercept, area_total, area_gini, cells_nonpositive_area, perimeter_mean]
    RecordRequest:
      description: "Recording times and the largest side number K (3..1000, default 12) of p_3..p_K: a list of times; {times, K, statistics}; or {every, from (default 0), to (default: the last of --max-ensemble-times times), K, statistics}."
      oneOf:
        - type: array
          items: {type: number, minimum: 0}
        - type: object
          required: [times]
          additionalProperties: false
          properties:
            times:
              type: array
              items: {type: number, minimum: 0}
            K: {type: integer, minimum: 3, maximum: 1000}
            statistics: {$ref: "#/components/schemas/RecordedStatistics"}
        - type: object
          required: [every]
          additionalProperties: false
          properties:
            every: {type: number, exclusiveMinimum: 0}
            from: {type: number, minimum: 0}
            to: {type: number, minimum: 0}
            K: {type: integer, minimum: 3, maximum: 1000}
            statistics: {$ref: "#/components/schemas/RecordedStatistics"}
    Series:
      type: object
      description: "A session's recorded points as columns, one entry per point recorded so far (points of them): t, cells, gel_fraction, error_estimate (deterministic models only), p3..pK (the fraction of cells with n sides; null where undefined) and one column per recorded statistic. Every member not named here is a column (propertyNames says which names occur)."
      required: [K, times, points, t, cells, gel_fraction, provenance]
      properties:
        K: {type: integer, minimum: 3, maximum: 1000}
        statistics:
          $ref: "#/components/schemas/RecordedStatistics"
          description: the statistics recorded (present when any is)
        times:
          type: array
          description: every recording time asked for
          items: {type: number, minimum: 0}
        points: {type: integer, minimum: 0}
        t: {$ref: "#/components/schemas/Column"}
        cells: {$ref: "#/components/schemas/Column"}
        gel_fraction: {$ref: "#/components/schemas/Column"}
        error_estimate: {$ref: "#/components/schemas/Column"}
        provenance: {$ref: "#/components/schemas/Provenance"}
      propertyNames:
        pattern: "^(K|statistics|times|points|t|cells|gel_fraction|error_estimate|provenance|p[0-9]+|mean_sides|mu2|aboav_a|aboav_mu2|weaire_mean_n_m|m_uncorrelated|neighbour_side_correlation|lewis_slope|lewis_intercept|area_total|area_gini|cells_nonpositive_area|perimeter_mean)$"
      additionalProperties: {$ref: "#/components/schemas/Column"}
    Column:
      type: array
      description: one value per time; null where the quantity has no value
      items: {type: [number, "null"]}
    Columns:
      type: object
      description: "Quantity -> values at each time: t, cells, gel_fraction, error_estimate (deterministic models only), p3..pK (fractions of cells with n sides), u3..uK (cells with n sides per initial cell) and the recorded statistics (null at a time where any replica has no value)."
      required: [t, cells, gel_fraction]
      properties:
        t: {$ref: "#/components/schemas/Column"}
        cells: {$ref: "#/components/schemas/Column"}
        gel_fraction: {$ref: "#/components/schemas/Column"}
        error_estimate: {$ref: "#/components/schemas/Column"}
      propertyNames:
        pattern: "^(t|cells|gel_fraction|error_estimate|[pu][0-9]+|mean_sides|mu2|aboav_a|aboav_mu2|weaire_mean_n_m|m_uncorrelated|neighbour_side_correlation|lewis_slope|lewis_intercept|area_total|area_gini|cells_nonpositive_area|perimeter_mean)$"
      additionalProperties: {$ref: "#/components/schemas/Column"}
    EnsembleState:
      type: string
      description: "queued (waiting for the runner), running, done (GET .../result), cancelled, failed (error says why)."
      enum: [queued, running, done, cancelled, failed]
    Ensemble:
      type: object
      required: [id, state, model, preset, seed, cells, replicas, K, paths, times, replicas_done, points_done, elapsed_seconds, eta_seconds, result, memory_bytes, where, provenance]
      additionalProperties: false
      properties:
        id: {type: string}
        state: {$ref: "#/components/schemas/EnsembleState"}
        model: {$ref: "#/components/schemas/ModelName"}
        preset: {type: string}
        seed: {type: integer, minimum: 0, description: "the base seed (given, or chosen by the daemon)"}
        cells: {type: integer, minimum: 0, description: "as requested; 0 when the preset implies its size"}
        replicas: {type: integer, minimum: 1}
        K: {type: integer, minimum: 3, maximum: 1000}
        paths: {type: boolean}
        times: {type: integer, minimum: 0, description: how many times each replica reports}
        replicas_done: {type: integer, minimum: 0}
        points_done: {type: integer, minimum: 0, description: "(replica, time) points computed, out of replicas x times"}
        elapsed_seconds: {type: number, minimum: 0}
        eta_seconds: {type: [number, "null"], minimum: 0}
        result: {type: string, description: the result's path (there once state is done)}
        memory_bytes: {type: integer, minimum: 0, description: the memory reserved for the ensemble now}
        error: {type: string, description: why it failed}
        where: {type: string, enum: [local, cluster], description: "where it runs: the daemon's threads, or foam-ensemble through --cluster-launcher"}
        ranks: {type: integer, minimum: 1, description: "a cluster ensemble's ranks"}
        provenance: {$ref: "#/components/schemas/Provenance"}
    EnsembleResult:
      type: object
      required: [model, preset, initial_cells, replicas, seed, K, times, mean, se, provenance]
      additionalProperties: false
      properties:
        model: {$ref: "#/components/schemas/ModelName"}
        preset: {type: string}
        initial_cells: {type: integer, minimum: 1}
        replicas: {type: integer, minimum: 1}
        seed: {type: integer, minimum: 0}
        K: {type: integer, minimum: 3, maximum: 1000}
        times:
          type: array
          items: {type: number, minimum: 0}
        mean: {$ref: "#/components/schemas/Columns"}
        se:
          $ref: "#/components/schemas/Columns"
          description: standard errors of the means (null for one replica)
        paths:
          type: array
          description: every replica's values (paths true)
          items:
            type: object
            required: [replica, seed, t, cells, gel_fraction]
            properties:
              replica: {type: integer, minimum: 0}
              seed: {type: integer, minimum: 0}
              t: {$ref: "#/components/schemas/Column"}
              cells: {$ref: "#/components/schemas/Column"}
              gel_fraction: {$ref: "#/components/schemas/Column"}
              error_estimate: {$ref: "#/components/schemas/Column"}
            propertyNames:
              pattern: "^(replica|seed|t|cells|gel_fraction|error_estimate|[pu][0-9]+|mean_sides|mu2|aboav_a|aboav_mu2|weaire_mean_n_m|m_uncorrelated|neighbour_side_correlation|lewis_slope|lewis_intercept|area_total|area_gini|cells_nonpositive_area|perimeter_mean)$"
            additionalProperties: {$ref: "#/components/schemas/Column"}
        provenance: {$ref: "#/components/schemas/Provenance"}
