openapi: 3.1.0
# The one description of standd's HTTP API. The build turns this file into the JSON that
# GET /v1/openapi.json serves (scripts/openapi_to_cpp.py); tests/http/test_openapi.cpp holds it
# against the router's route table and tests/daemon/e2e_openapi.py validates real replies of a
# session against it. docs/api.md is the prose; where the two disagree, both are wrong.
info:
  title: standd HTTP API
  version: 0.1.0
  summary: Calibrate an IMU on a rotary test stand through standd, the stand's daemon.
  description: |
    standd serves HTTP/1.1 and JSON on one address (`[daemon] api` in standd.toml): a Unix
    socket (default `/run/standd/api.sock`, mode 0660, no authentication: the file mode is the
    access control) or a TCP port (`Authorization: Bearer <token>` on every route but
    `/v1/health` and `/v1/health/live`). docs/api.md describes the behaviour in prose.

    Conventions that hold on every route:

    - Bodies are JSON (`application/json`) except positions.csv (`text/csv`), the raw samples
      (`application/octet-stream`), `/metrics` (`text/plain; version=0.0.4; charset=utf-8`) and
      the event stream (`text/event-stream`).
    - Every 4xx/5xx body is `{"error": "<sentence>"}` (schema `Error`), a refused request body
      sometimes with `byte` or `field` saying where.
    - Every response carries `Server: standd` and `Cache-Control: no-store` (the event stream
      `no-cache`).
    - Query strings are ignored. Session ids and plan names in paths are 1..128 of
      `A-Z a-z 0-9 . _ -`, not `.` or `..`; anything else is 400 before any work is done.
    - A path not listed here is 404 `{"error": "no route /…"}` (401 first on TCP without the
      token: an unauthenticated client learns nothing about the routes).
    - A listed path with a method it does not list is **405** with `Allow` naming the methods
      it takes (response `MethodNotAllowed`; `HEAD` is not supported either).
    - Connection-level replies, possible on every route: **400** malformed HTTP, **408** an
      idle connection closed for a newcomer, **413** a body over 1 MiB (1 048 576 bytes, exactly
      1 MiB is accepted), **431** request line and header fields over 16 KiB, **503**
      `{"error": "too many connections"}` with `Retry-After: 1` when no connection slot can be
      freed, **500** an internal error (logged; the daemon carries on).

    Units: SI (m/s², rad/s, rad, s) unless a name ends in `_deg` (degrees), `_dps` (°/s),
    `_dps2` (°/s²), `_s` (seconds), `_hz` (Hz), `_mb` (MiB). Times are UTC ISO 8601 strings
    (`2026-12-20T11:32:05Z`), empty where the moment has not come yet.
  license:
    name: see the project's LICENSE file
servers:
  - url: http://localhost
    description: >-
      The Unix socket (`[daemon] api = "unix:/run/standd/api.sock"`): e.g. `curl --unix-socket
      /run/standd/api.sock http://localhost/v1/health`. No token.
  - url: http://127.0.0.1:8650
    description: >-
      A TCP listener (`[daemon] api = "tcp:127.0.0.1:8650"`): the bearer token of
      `daemon.token_file` on every route but the two health probes.
security:
  - bearerToken: []
tags:
  - name: health
  - name: stand
  - name: plans
  - name: sessions
  - name: session data
  - name: meta

paths:
  /:
    get:
      operationId: getDashboard
      tags: [meta]
      summary: The web dashboard (docs/dashboard.md)
      description: >-
        index.html of the dashboard, from `[daemon] www_dir` (or standd's `--www DIR`). The page's
        other files are served the same way at `/NAME.EXT` (a file directly in that directory)
        and Debian's Chart.js at `/js/chart.js`; none of them is part of the API. No token: the
        page holds no data and asks for the token itself, sending it as a bearer header on the
        API calls. Every reply carries a strict `Content-Security-Policy`,
        `X-Content-Type-Options: nosniff`, `Referrer-Policy: no-referrer` and an `ETag`.
      security: []
      parameters:
        - name: If-None-Match
          in: header
          required: false
          schema: {type: string}
      responses:
        '200':
          description: The page.
          headers:
            ETag: {schema: {type: string}}
            Content-Security-Policy: {schema: {type: string}}
          content:
            text/html:
              schema: {type: string}
        '304':
          description: Not modified (the `If-None-Match` matched the ETag); no body.
        '400': {$ref: '#/components/responses/BadRequest'}
        '404': {$ref: '#/components/responses/NotFound'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /metrics:
    get:
      operationId: getMetrics
      tags: [meta]
      summary: Prometheus metrics
      description: >-
        Prometheus text format 0.0.4: sessions by state (every state, zeros included), sessions
        created, steps finished, IMU frames/samples/decode errors/lost samples/rate, IMU reopens,
        Modbus errors, table link, readiness, latched faults by axis, move counts and times.
      responses:
        '200':
          description: The metrics text, each family once with `# HELP` and `# TYPE`.
          content:
            text/plain:
              schema:
                type: string
                description: '`Content-Type: text/plain; version=0.0.4; charset=utf-8`.'
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/openapi.json:
    get:
      operationId: getOpenApi
      tags: [meta]
      summary: This description, as JSON
      description: >-
        docs/openapi.yaml converted to JSON when standd was built: the document that describes
        the running daemon's version. On TCP it needs the token like every route but the health
        probes (the route table is not told to a client without it); the same file ships as
        docs/openapi.yaml.
      responses:
        '200':
          description: The OpenAPI 3.1 document.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/OpenApiDocument'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/health:
    get:
      operationId: getHealth
      tags: [health]
      summary: Readiness — can the stand run a session now
      description: >-
        200 with `"status": "ok"` only when the stand can run a session now, 503 with
        `"status": "degraded"` and the problems otherwise. Point a load balancer or a readiness
        probe here; a liveness probe belongs on /v1/health/live. No token needed on TCP.
      security: []
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema:
                allOf:
                  - {$ref: '#/components/schemas/Health'}
                  - properties:
                      status: {const: ok}
                      ready: {const: true}
        '400': {$ref: '#/components/responses/BadRequest'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503':
          description: >-
            Not ready (the health body with `"status": "degraded"` and its problems), or no
            connection slot free (`{"error": "too many connections"}`, `Retry-After: 1`).
          headers:
            Retry-After: {$ref: '#/components/headers/RetryAfter'}
          content:
            application/json:
              schema:
                anyOf:
                  - allOf:
                      - {$ref: '#/components/schemas/Health'}
                      - properties:
                          status: {const: degraded}
                          ready: {const: false}
                  - {$ref: '#/components/schemas/Error'}

  /v1/health/live:
    get:
      operationId: getLiveness
      tags: [health]
      summary: Liveness — the event loop answers
      description: >-
        Answered by the HTTP layer itself whenever standd's event loop runs; never depends on
        the stand. No token needed on TCP.
      security: []
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema:
                type: object
                required: [status]
                additionalProperties: false
                properties:
                  status: {const: alive}
        '400': {$ref: '#/components/responses/BadRequest'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/stand:
    get:
      operationId: getStand
      tags: [stand]
      summary: The table's axes and the IMU link
      description: >-
        The table facts are the table thread's last read (every 250 ms when idle, every poll
        during a session).
      responses:
        '200':
          description: The stand.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Stand'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/stand/reset:
    post:
      operationId: resetStand
      tags: [stand]
      summary: Clear the drives' latched faults
      description: >-
        The table thread reads every axis, writes the axis's `command.reset` value to each one
        whose fault bit is set, then reads until the faults are gone (at most 2 s). No request
        body (any is ignored). Every reset is written to the log with the client (audit).
      responses:
        '200':
          description: 'No axis holds a fault afterwards (also when none did before, `"cleared": []`).'
          content:
            application/json:
              schema: {$ref: '#/components/schemas/StandReset'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: >-
            An axis still holds its fault (the reset body, `still_faulted` non-empty), or a
            session runs / the table is busy (`Error`).
          content:
            application/json:
              schema:
                anyOf:
                  - {$ref: '#/components/schemas/StandReset'}
                  - {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503':
          description: 'The table link is down (`table link down: …`), or no connection slot.'
          headers:
            Retry-After: {$ref: '#/components/headers/RetryAfter'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '504':
          description: The table thread did not answer within 10 s.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}

  /v1/plans:
    get:
      operationId: listPlans
      tags: [plans]
      summary: Every plan in plans_dirs, with what it resolves on this stand
      description: >-
        One entry per `*.toml` of `[daemon] plans_dirs` (the first directory wins for a name).
        A plan that does not parse is listed with its error instead of its summary.
      responses:
        '200':
          description: The plans.
          content:
            application/json:
              schema:
                type: object
                required: [plans]
                properties:
                  plans:
                    type: array
                    items:
                      anyOf:
                        - {$ref: '#/components/schemas/PlanSummary'}
                        - {$ref: '#/components/schemas/PlanParseError'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/plans/{name}:
    parameters:
      - {$ref: '#/components/parameters/PlanName'}
    get:
      operationId: getPlan
      tags: [plans]
      summary: One plan with its planned steps
      responses:
        '200':
          description: The plan's summary and its planned steps.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/PlanDetail'}
        '400':
          description: An invalid plan name (`invalid plan name '…' (1..128 of A-Z a-z 0-9 . _ -)`), or malformed HTTP.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          description: No plan of that name in plans_dirs.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '422':
          description: The plan file does not parse (the error names file, line and key).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions:
    get:
      operationId: listSessions
      tags: [sessions]
      summary: Every session in the index
      responses:
        '200':
          description: The sessions, oldest first.
          content:
            application/json:
              schema:
                type: object
                required: [sessions]
                additionalProperties: false
                properties:
                  sessions:
                    type: array
                    items: {$ref: '#/components/schemas/Session'}
        '400': {$ref: '#/components/responses/BadRequest'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}
    post:
      operationId: createSession
      tags: [sessions]
      summary: Start a calibration session
      description: >-
        The body must parse as JSON whatever its `Content-Type` says. It is checked before
        anything is created (400, located by byte or field); then the plan is admitted against
        the stand (404 unknown name, 422 travel, bounds or observability); a refused POST leaves
        nothing behind.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/SessionRequest'}
      responses:
        '201':
          description: The session was created and queued.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Session'}
        '400':
          description: >-
            The body is empty, not JSON (`byte`), not an object, nested deeper than 64
            levels, has a key twice (`field` is its path, `plan.step[1].angles_deg.outer`), a
            number beyond a double, a missing or ill-typed `plan`, a `dut`/`label` not a string,
            over 256 bytes or with a control character (`field`), an unknown key; or the named
            plan does not parse; or malformed HTTP.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          description: No plan of that name in plans_dirs.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: A session is already running, the stand is busy, or an axis holds a latched fault (naming the axis and how to clear it).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '422':
          description: >-
            The plan does not fit the stand: travel beyond an axis's limits (naming the step,
            axis and angle), numbers out of bounds (settle/dwell 0..3600 s, rates 0.1 °/s ..
            max_rate_dps, at most 10 000 steps, a plan text of at most 1 MiB), or a triad to
            calibrate left unobservable.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503':
          description: A storage fault other than a full disk (EIO, permissions), or no connection slot.
          headers:
            Retry-After: {$ref: '#/components/headers/RetryAfter'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '507': {$ref: '#/components/responses/InsufficientStorage'}

  /v1/sessions/{id}:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    get:
      operationId: getSession
      tags: [sessions]
      summary: One session
      responses:
        '200':
          description: The session.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Session'}
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/abort:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    post:
      operationId: abortSession
      tags: [sessions]
      summary: Abort a session (the table is stopped)
      description: No request body (any is ignored). The session ends `aborted` shortly after.
      responses:
        '202':
          description: The abort is under way; the session as it is now.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Session'}
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: The session has already ended (`session ID is done`).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/resume:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    post:
      operationId: resumeSession
      tags: [sessions]
      summary: Resume an interrupted session from its first unfinished step
      description: No request body (any is ignored). The steps left are planned from where the table stands.
      responses:
        '202':
          description: The session is queued again.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Session'}
        '400':
          description: An invalid session id, the session's stored plan no longer parses, or malformed HTTP.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: The session is not interrupted, another runs, or an axis holds a latched fault.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '422':
          description: The steps left do not fit the stand from where the table stands.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}
        '507': {$ref: '#/components/responses/InsufficientStorage'}

  /v1/sessions/{id}/confirm:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    post:
      operationId: confirmSession
      tags: [sessions]
      summary: Confirm the operator prompt of a waiting session
      description: No request body (any is ignored).
      responses:
        '200':
          description: Confirmed; the session as it is now (still `waiting` until the engine moves on).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Session'}
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: The session is not waiting for a confirm.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/events:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    get:
      operationId: sessionEvents
      tags: [sessions]
      summary: The session's events as Server-Sent Events
      description: |
        `200`, `Content-Type: text/event-stream`, `Cache-Control: no-cache`, `Connection: close`;
        the stream is the body (no chunking), ended by the server closing the connection after
        the `end` event. Each event is

        ```
        id: <id>
        event: <name>
        data: <one line of JSON>

        ```

        | event | when | data |
        |---|---|---|
        | `state` | first, at once, with the current state; then on every state change | `Session` (schema `EventStateData`) |
        | `step` | after every finished step | `Session` plus `row`, that step's measurement (schema `EventStepData`) |
        | `end` | after a terminal state (`done`, `failed`, `aborted`, or `interrupted` at shutdown), also at once after `state` when subscribing to a finished session; the last event | `Session` (schema `EventEndData`) |

        `id:` is the event's sequence number within its session (decimal, 1 for the first
        event the session emitted, one more for each after it), so it names the event whatever
        connection carried it. A client that reconnects sends the last id it received in
        `Last-Event-ID` and gets the events after it, then the live ones. A comment line (one
        that starts with `:`, e.g. `: keepalive`) comes every 15 s so that proxies and clients
        see the connection alive; clients ignore it. An unknown session is a plain 404 JSON
        reply, not a stream.
      parameters:
        - name: Last-Event-ID
          in: header
          required: false
          description: >-
            The `id:` of the last event received before a reconnect (the session's sequence
            number of that event); the stream resumes with the event after it.
          schema:
            type: string
            pattern: '^[0-9]{1,20}$'
      responses:
        '200':
          description: The event stream.
          content:
            text/event-stream:
              schema:
                type: string
                description: >-
                  SSE framing (`id:`, `event:`, `data:` lines, a blank line ends an event);
                  the data of each event name is schema EventStateData, EventStepData or
                  EventEndData.
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/result:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    get:
      operationId: getResult
      tags: [session data]
      summary: The calibration result of a finished session
      responses:
        '200':
          description: result.json (docs/formats.md) plus `record`, the session record.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Result'}
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: The session has no result (not `done`).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/positions.csv:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
    get:
      operationId: getPositionsCsv
      tags: [session data]
      summary: The finished steps as positions.csv
      responses:
        '200':
          description: >-
            One row per finished step after a header line (`#` comment lines may lead):
            `index, kind, t_start, t_end, samples, cmd_<axis>_deg, enc_<axis>_deg, qw..qz,
            alpha_deg, beta_deg, gamma_deg, qw_cmd..qz_cmd, rate_x..z (rad/s), acc_x..z (m/s²),
            gyro_x..z (rad/s), acc_std_x..z, gyro_std_x..z` (docs/formats.md gives each column).
          content:
            text/csv:
              schema:
                type: string
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/NoSession'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '409':
          description: The session has no finished step yet.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

  /v1/sessions/{id}/samples/{n}.npy:
    parameters:
      - {$ref: '#/components/parameters/SessionId'}
      - name: n
        in: path
        required: true
        description: The step, 0-based, 1..6 decimal digits (`3.npy` and `003.npy` are the same step).
        schema:
          type: string
          pattern: '^[0-9]{1,6}$'
    get:
      operationId: getSamplesNpy
      tags: [session data]
      summary: The raw IMU samples of one step
      responses:
        '200':
          description: >-
            NPY (format 1.0, as `numpy.save` writes it): float64 little-endian, C order, shape
            (N, 7), columns `t` (s, monotonic), `acc_x, acc_y, acc_z` (m/s²), `gyro_x, gyro_y,
            gyro_z` (rad/s).
          content:
            application/octet-stream:
              schema:
                type: string
                contentMediaType: application/octet-stream
        '400': {$ref: '#/components/responses/InvalidSessionId'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404':
          description: No such session, or the session has no samples of that step (yet).
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Error'}
        '408': {$ref: '#/components/responses/RequestTimeout'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '431': {$ref: '#/components/responses/HeaderTooLarge'}
        '500': {$ref: '#/components/responses/InternalError'}
        '503': {$ref: '#/components/responses/ServiceUnavailable'}

components:
  securitySchemes:
    bearerToken:
      type: http
      scheme: bearer
      description: >-
        On a TCP listener only: the token of `daemon.token_file`, compared in constant time.
        A missing or wrong token gets 401 with `WWW-Authenticate: Bearer realm="standd"`. The
        Unix socket takes no token (its 0660 file mode is the access control).

  parameters:
    SessionId:
      name: id
      in: path
      required: true
      description: A session id as standd gives it; 1..128 of `A-Z a-z 0-9 . _ -`, not `.` or `..`.
      schema: {$ref: '#/components/schemas/Name'}
    PlanName:
      name: name
      in: path
      required: true
      description: A plan name (the file stem in plans_dirs); the alphabet of a session id.
      schema: {$ref: '#/components/schemas/Name'}

  headers:
    RetryAfter:
      description: Seconds to wait before retrying (sent with the connection-slot 503).
      schema:
        type: string
        pattern: '^[0-9]+$'
    Allow:
      required: true
      description: The methods the path takes, comma-separated (`GET, POST`).
      schema:
        type: string
    WwwAuthenticate:
      required: true
      schema:
        const: Bearer realm="standd"

  responses:
    BadRequest:
      description: 'Malformed HTTP (`malformed HTTP request: …`).'
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    InvalidSessionId:
      description: >-
        An invalid session id (`invalid session id '…' (1..128 of A-Z a-z 0-9 . _ -)`), refused
        before anything is looked up; or malformed HTTP.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    Unauthorized:
      description: 'TCP only — the bearer token is missing or wrong (`authentication required: Authorization: Bearer <token>`).'
      headers:
        WWW-Authenticate: {$ref: '#/components/headers/WwwAuthenticate'}
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    NoSession:
      description: No session of that id (`no session ID`).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    NotFound:
      description: No route of that path (`no route /…`).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    MethodNotAllowed:
      description: >-
        A listed path with a method it does not list (`method DELETE not allowed on /v1/sessions
        (allowed: GET, POST)`); `Allow` names the methods of the path as listed in this document.
      headers:
        Allow: {$ref: '#/components/headers/Allow'}
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    RequestTimeout:
      description: >-
        A connection that had sent no request was closed to give its slot to a newcomer
        (`{"error":"no request on this connection; closed for another"}`); retry.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    PayloadTooLarge:
      description: A request body over 1 MiB (1 048 576 bytes); the connection is closed.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    HeaderTooLarge:
      description: The request line and header fields over 16 KiB; the connection is closed.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    InternalError:
      description: An exception in the daemon (`internal error in …`), logged; the daemon carries on.
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    ServiceUnavailable:
      description: Every connection slot is in use and none could be freed (`too many connections`).
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
    InsufficientStorage:
      description: >-
        `state_dir` has less free space than `[daemon] min_free_mb`, or a write met a full disk
        (`not enough free space: …`).
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}

  schemas:
    Name:
      type: string
      pattern: '^[A-Za-z0-9._-]{1,128}$'
      not: {enum: ['.', '..']}

    Error:
      description: >-
        The body of every 4xx/5xx. A refused request body of POST /v1/sessions may say where:
        `byte` (1-based offset of a JSON syntax error) or `field` (the key, or the path of a
        repeated key, `plan.step[1].angles_deg.outer`).
      type: object
      required: [error]
      additionalProperties: false
      properties:
        error:
          type: string
          minLength: 1
          description: One sentence; client bytes in it are reduced to printable ASCII.
        byte:
          type: integer
          minimum: 0
        field:
          type: string

    OpenApiDocument:
      type: object
      required: [openapi, info, paths]
      properties:
        openapi:
          type: string
          pattern: '^3\.1\.[0-9]+$'
        info:
          type: object
        paths:
          type: object

    NumberOrNull:
      description: A number, or null where the value could not be computed (not resolved, 0/0).
      type: [number, 'null']

    Vec3:
      description: x, y, z.
      type: array
      minItems: 3
      maxItems: 3
      items: {$ref: '#/components/schemas/NumberOrNull'}

    Matrix3:
      description: A 3×3 matrix, rows.
      type: array
      minItems: 3
      maxItems: 3
      items:
        type: array
        minItems: 3
        maxItems: 3
        items: {$ref: '#/components/schemas/NumberOrNull'}

    Pairs:
      description: The coupled axis pairs.
      type: object
      required: [xy, xz, yz]
      additionalProperties: false
      properties:
        xy: {$ref: '#/components/schemas/NumberOrNull'}
        xz: {$ref: '#/components/schemas/NumberOrNull'}
        yz: {$ref: '#/components/schemas/NumberOrNull'}

    TriadSigma:
      description: 1σ of each of the nine parameters, in their layout and units.
      type: object
      required: [bias, scale_error, nonorthogonality]
      additionalProperties: false
      properties:
        bias: {$ref: '#/components/schemas/Vec3'}
        scale_error: {$ref: '#/components/schemas/Vec3'}
        nonorthogonality: {$ref: '#/components/schemas/Pairs'}

    SolvedTriad:
      description: >-
        One triad's estimate of `y = (I + M)x + B` (docs/formats.md, "result.json"). A parameter
        the positions cannot resolve is null, and so is its sigma.
      type: object
      required: [bias, scale_error, nonorthogonality, sigma, compensation, residual_rms, rank,
                 condition_number, unobservable, rows, outlier_rows, sigma_from_residuals]
      additionalProperties: false
      properties:
        bias:
          $ref: '#/components/schemas/Vec3'
          description: B, m/s² (accelerometer) or rad/s (gyroscope).
        scale_error:
          $ref: '#/components/schemas/Vec3'
          description: Scale-factor errors e_j, dimensionless.
        nonorthogonality:
          $ref: '#/components/schemas/Pairs'
          description: Coupled pairs p_jk = 2 P_jk, dimensionless (rad).
        sigma: {$ref: '#/components/schemas/TriadSigma'}
        compensation:
          type: object
          description: '`x̂ = matrix · (y − bias)`.'
          required: [matrix, bias]
          additionalProperties: false
          properties:
            matrix: {$ref: '#/components/schemas/Matrix3'}
            bias: {$ref: '#/components/schemas/Vec3'}
        misalignment:
          $ref: '#/components/schemas/Matrix3'
          description: Vector method only, the full M.
        residual_rms:
          $ref: '#/components/schemas/NumberOrNull'
          description: RMS of the fit's residuals in the triad's units.
        rank: {type: integer, minimum: 0}
        condition_number: {$ref: '#/components/schemas/NumberOrNull'}
        unobservable:
          description: Names (`nonorthogonality.xy`) or combinations the positions cannot resolve.
          type: array
          items: {type: string}
        rows: {type: integer, minimum: 0}
        outlier_rows:
          description: Position indexes whose residual does not fit.
          type: array
          items: {type: integer}
        sigma_from_residuals: {type: boolean}

    UnidentifiedTriad:
      description: A triad that was not solved (not calibrated by the plan, no rows, no latitude).
      type: object
      required: [identifiable, reason]
      additionalProperties: false
      properties:
        identifiable: {const: false}
        reason: {type: string}

    Triad:
      oneOf:
        - {$ref: '#/components/schemas/SolvedTriad'}
        - {$ref: '#/components/schemas/UnidentifiedTriad'}

    LiveTriad:
      description: The live Kalman estimate of a triad (SolvedTriad without compensation, outlier_rows, sigma_from_residuals).
      type: object
      required: [bias, scale_error, nonorthogonality, sigma]
      properties:
        bias: {$ref: '#/components/schemas/Vec3'}
        scale_error: {$ref: '#/components/schemas/Vec3'}
        nonorthogonality: {$ref: '#/components/schemas/Pairs'}
        sigma: {$ref: '#/components/schemas/TriadSigma'}
        residual_rms: {$ref: '#/components/schemas/NumberOrNull'}
        rank: {type: integer}
        condition_number: {$ref: '#/components/schemas/NumberOrNull'}
        unobservable:
          type: array
          items: {type: string}
        rows: {type: integer}

    LiveEstimate:
      description: >-
        The live estimate after the steps so far (docs/noise-and-ekf.md). Open to more keys
        (another triad's estimate may be added). `accelerometer` and `gyroscope` each appear
        once that triad has an estimate; the target keys only for a triad the plan's
        `[stop_early]` gives targets (docs/plans.md, "Stopping early").
      type: object
      required: [steps, method]
      properties:
        steps: {type: integer, minimum: 0, description: Static steps the accelerometer filter includes.}
        method: {type: string, description: '`ekf`.'}
        accelerometer: {$ref: '#/components/schemas/LiveTriad'}
        targets:
          description: The plan's `[stop_early] accelerometer` sigma targets, by parameter group.
          type: object
        worst: {$ref: '#/components/schemas/LiveWorst'}
        targets_met: {type: boolean, description: Every accelerometer sigma with a target is below it (rank 9).}
        gyroscope: {$ref: '#/components/schemas/LiveTriad'}
        gyroscope_steps: {type: integer, minimum: 0, description: Rate steps the gyroscope re-solve includes.}
        gyroscope_method: {type: string, description: '`nonlinear`.'}
        gyroscope_targets:
          description: The plan's `[stop_early] gyroscope` sigma targets, by parameter group.
          type: object
        gyroscope_worst: {$ref: '#/components/schemas/LiveWorst'}
        gyroscope_targets_met: {type: boolean, description: Every gyroscope sigma with a target is below it (a re-solve at rank 9).}

    LiveWorst:
      description: The parameter furthest from its target.
      type: object
      required: [parameter, sigma, target, ratio]
      properties:
        parameter: {type: string}
        sigma: {type: number}
        target: {type: number}
        ratio: {type: number, description: sigma / target.}

    StoppedEarly:
      description: >-
        The plan's `[stop_early]` skipped steps: every triad they inform had met its targets
        (docs/plans.md, "Stopping early").
      type: object
      required: [after_steps, steps_skipped, reason, targets]
      additionalProperties: false
      properties:
        after_steps: {type: integer, minimum: 0, description: Steps taken.}
        steps_skipped: {type: integer, minimum: 0}
        skipped: {type: array, items: {type: integer, minimum: 0}, description: The skipped steps' indices (0-based).}
        reason: {type: string}
        targets: {type: object, description: The accelerometer's targets (empty without).}
        gyroscope_targets: {type: object, description: The gyroscope's targets, when it has any.}

    SessionState:
      type: string
      enum: [queued, homing, moving, settling, acquiring, waiting, solving, done, failed, aborted,
             interrupted]

    SessionFields:
      description: The fields of a session; `Session` is exactly these.
      type: object
      required: [id, state, step, steps, eta_s, error, plan, dut, label, created, started, ended]
      properties:
        id: {$ref: '#/components/schemas/Name'}
        state: {$ref: '#/components/schemas/SessionState'}
        step: {type: integer, minimum: 0, description: Finished steps.}
        steps: {type: integer, minimum: 0, description: Steps of the plan.}
        eta_s: {type: number, minimum: 0, description: Estimated time remaining, s.}
        error:
          type: string
          description: Why the session failed, was aborted or interrupted; else empty.
        plan: {type: string, description: The plan's name.}
        dut: {type: string, description: The device under test, as given.}
        label: {type: string}
        created: {type: string, description: UTC ISO 8601.}
        started: {type: string, description: UTC ISO 8601.}
        ended: {type: string, description: UTC ISO 8601; empty until the session ends.}
        prompt: {type: string, description: 'Only while `waiting`: what the operator must do before confirming.'}
        outcome:
          description: Once known; `fail` is a parameter outside its `[limits]` or not estimated.
          enum: [pass, fail, error, aborted]
        live: {$ref: '#/components/schemas/LiveEstimate'}
        stopped_early: {$ref: '#/components/schemas/StoppedEarly'}
        damaged:
          type: string
          description: 'Only when startup found a file of the session unusable (`record.json: …`).'

    Session:
      $ref: '#/components/schemas/SessionFields'
      unevaluatedProperties: false

    SessionRequest:
      type: object
      required: [plan]
      additionalProperties: false
      properties:
        plan:
          description: >-
            A plan name (resolved in `[daemon] plans_dirs`) or an inline plan: the plan's TOML
            (docs/plans.md) as a JSON object, ASCII keys.
          oneOf:
            - {type: string, minLength: 1}
            - {type: object}
        dut:
          type: string
          maxLength: 256
          pattern: '^[^\u0000-\u001f\u007f-\u009f]*$'
          description: At most 256 bytes of UTF-8, printable (no C0, DEL or C1 character).
        label:
          type: string
          maxLength: 256
          pattern: '^[^\u0000-\u001f\u007f-\u009f]*$'
          description: At most 256 bytes of UTF-8, printable.

    StepRow:
      description: One finished step's measurement (means over the step's samples).
      type: object
      required: [index, kind, samples, enc_deg, cmd_deg, acc, gyro]
      additionalProperties: false
      properties:
        index: {type: integer, minimum: 0}
        kind: {enum: [static, rate]}
        samples: {type: integer, minimum: 0}
        enc_deg:
          description: Each axis's encoder angle, degrees, by axis name.
          type: object
          additionalProperties: {type: number}
        cmd_deg:
          description: >-
            Each axis's commanded angle, degrees, by axis name (the evidence beside enc_deg;
            the dashboard's stand view shows it).
          type: object
          additionalProperties: {type: number}
        acc: {$ref: '#/components/schemas/Vec3', description: 'Mean specific force, m/s².'}
        gyro: {$ref: '#/components/schemas/Vec3', description: Mean angular rate, rad/s.}

    EventStateData:
      description: Data of event `state`.
      $ref: '#/components/schemas/Session'
    EventEndData:
      description: Data of event `end`.
      $ref: '#/components/schemas/Session'
    EventStepData:
      description: Data of event `step`.
      $ref: '#/components/schemas/SessionFields'
      required: [row]
      properties:
        row: {$ref: '#/components/schemas/StepRow'}
      unevaluatedProperties: false

    Health:
      type: object
      required: [status, ready, problems, version, station, table_connected, faults, interlock_ok,
                 imu_streaming, busy]
      additionalProperties: false
      properties:
        status: {enum: [ok, degraded]}
        ready: {type: boolean}
        problems:
          description: One sentence per reason it is not ready; empty when ready.
          type: array
          items: {type: string}
        version: {type: string, description: The software version.}
        station: {type: string, description: '`[daemon] station`.'}
        table_connected: {type: boolean}
        faults:
          description: Every axis whose fault bit reads 1.
          type: array
          items:
            type: object
            required: [axis, watchdog]
            additionalProperties: false
            properties:
              axis: {type: string}
              watchdog: {type: boolean, description: The drive's communication watchdog caused it.}
        interlock_ok: {type: boolean}
        imu_streaming: {type: boolean}
        busy: {type: boolean, description: A session is queued or running.}

    StandAxis:
      type: object
      required: [continuous, max_accel_dps2]
      additionalProperties: false
      properties:
        continuous: {type: boolean, description: A slip-ring axis without travel limits.}
        max_accel_dps2: {type: number, description: °/s².}
        min_deg: {type: number, description: Limited axes only.}
        max_deg: {type: number, description: Limited axes only.}
        encoder_deg:
          type: number
          description: Degrees; on a continuous axis a single-turn encoder unwrapped.
        in_position: {type: boolean}
        fault: {type: boolean}
        watchdog: {type: boolean}
        interlock_ok: {type: boolean}

    Stand:
      type: object
      required: [station, table, imu, lab]
      additionalProperties: false
      properties:
        station: {type: string}
        lab:
          description: >-
            The lab database's delivery (docs/lab-database.md); null without [lab] database in
            standd.toml.
          oneOf:
            - type: 'null'
            - $ref: '#/components/schemas/LabDelivery'
        table:
          type: object
          required: [connected, error, modbus_errors, axis_order, axes]
          additionalProperties: false
          properties:
            connected: {type: boolean}
            error: {type: string, description: The last link error; empty while connected.}
            modbus_errors: {type: integer, minimum: 0}
            axis_order:
              description: The axes' names in the config's order, base (outer) first.
              type: array
              items: {type: string}
            axes:
              type: object
              additionalProperties: {$ref: '#/components/schemas/StandAxis'}
        imu:
          type: object
          additionalProperties: false
          properties:
            source: {type: string}
            rate_hz: {type: number, minimum: 0, description: From steady-state arrivals; 0 when nothing arrives.}
            frames: {type: integer, minimum: 0}
            samples: {type: integer, minimum: 0}
            errors: {type: integer, minimum: 0}
            lost: {type: integer, minimum: 0}
            last_sample_age_s: {$ref: '#/components/schemas/NumberOrNull'}
            last_error: {type: string}
            last_sample:
              description: The latest sample (absent before the first).
              type: object
              required: [acc_mps2, gyro_radps]
              additionalProperties: false
              properties:
                acc_mps2: {$ref: '#/components/schemas/Vec3', description: 'Specific force, m/s².'}
                gyro_radps: {$ref: '#/components/schemas/Vec3', description: Angular rate, rad/s.}
            link:
              type: object
              required: [state, reopens]
              additionalProperties: false
              properties:
                state: {enum: [starting, streaming, reopening, stopped]}
                reopens: {type: integer, minimum: 0}
                last_error: {type: string}
                next_attempt_in_s: {type: number, minimum: 0, description: While reopening.}

    LabDelivery:
      type: object
      required: [database, connected, outbox_depth, delivered, failures, last_error,
                 last_error_utc, last_delivery_utc, retry_in_s]
      additionalProperties: false
      properties:
        database: {type: string, description: 'lab.database, the URI (it never holds a password).'}
        connected: {type: boolean, description: standd holds a connection to the database.}
        outbox_depth:
          type: integer
          minimum: -1
          description: >-
            Finished sessions waiting in the outbox of standd.db; -1 when standd.db could not be
            read.
        delivered: {type: integer, minimum: 0, description: Sessions the database committed since start.}
        failures: {type: integer, minimum: 0, description: Failed attempts since start.}
        last_error:
          description: The error of the latest attempt; null once an attempt succeeded.
          type: [string, 'null']
        last_error_utc: {type: [string, 'null'], description: 'When it happened, ISO 8601 UTC.'}
        last_delivery_utc: {type: [string, 'null'], description: 'The latest delivery, ISO 8601 UTC.'}
        retry_in_s: {type: number, minimum: 0, description: 'The wait after the failure, 1 s doubling to at most 30 s; 0 when none.'}

    StandReset:
      type: object
      required: [cleared, still_faulted, axes]
      additionalProperties: false
      properties:
        cleared:
          type: array
          items: {type: string}
        still_faulted:
          type: array
          items:
            type: object
            required: [axis, reason]
            additionalProperties: false
            properties:
              axis: {type: string}
              reason: {type: string}
        axes:
          type: object
          additionalProperties:
            type: object
            required: [fault_before, watchdog_before, reset_written, fault_after]
            additionalProperties: false
            properties:
              fault_before: {type: boolean}
              watchdog_before: {type: boolean}
              reset_written: {type: boolean}
              fault_after: {type: boolean}
              error: {type: string}

    Variant:
      type: object
      required: [method, angles, accelerometer, gyroscope]
      additionalProperties: false
      properties:
        method: {enum: [linear, vector, nonlinear]}
        angles: {enum: [encoder, commanded]}
        accelerometer: {$ref: '#/components/schemas/Triad'}
        gyroscope: {$ref: '#/components/schemas/Triad'}

    ParameterVerdict:
      type: object
      required: [triad, parameter, value, sigma, limit, pass]
      additionalProperties: false
      properties:
        triad: {enum: [accelerometer, gyroscope]}
        parameter: {type: string, description: '`bias.x`, `scale_error.y`, `nonorthogonality.xz`, …'}
        value: {$ref: '#/components/schemas/NumberOrNull'}
        sigma: {$ref: '#/components/schemas/NumberOrNull'}
        limit: {type: number}
        pass: {type: boolean}

    Record:
      description: The session record (record.json).
      type: object
      required: [id, dut, label, station, software_version, config_sha256, plan, started, ended,
                 outcome, reason, steps_done, steps, parameters]
      additionalProperties: false
      properties:
        id: {type: string}
        dut: {type: string}
        label: {type: string}
        station: {type: string}
        software_version: {type: string}
        config_sha256: {type: string}
        plan: {type: string}
        started: {type: string}
        ended: {type: string}
        outcome: {enum: [pass, fail, error, aborted]}
        reason: {type: string}
        steps_done: {type: integer, minimum: 0}
        steps: {type: integer, minimum: 0}
        parameters:
          type: array
          items: {$ref: '#/components/schemas/ParameterVerdict'}
        stopped_early: {$ref: '#/components/schemas/StoppedEarly'}

    Result:
      description: result.json (docs/formats.md) plus `record`.
      type: object
      required: [method, angles, site, accelerometer, gyroscope, variants]
      additionalProperties: false
      properties:
        method: {enum: [nonlinear, linear, vector]}
        angles: {enum: [encoder, commanded]}
        site:
          type: object
          required: [latitude_deg, gravity_mps2]
          additionalProperties: false
          properties:
            latitude_deg: {$ref: '#/components/schemas/NumberOrNull'}
            gravity_mps2: {type: number, exclusiveMinimum: 0, description: m/s².}
        accelerometer: {$ref: '#/components/schemas/Triad'}
        gyroscope: {$ref: '#/components/schemas/Triad'}
        variants:
          description: The same steps solved by the linear and vector methods, encoder and commanded angles.
          type: array
          items: {$ref: '#/components/schemas/Variant'}
        live: {$ref: '#/components/schemas/LiveEstimate'}
        stopped_early: {$ref: '#/components/schemas/StoppedEarly'}
        record: {$ref: '#/components/schemas/Record'}

    Observability:
      description: What the plan's positions resolve of one triad on this stand.
      type: object
      required: [rank, unobservable]
      properties:
        rank: {type: integer, minimum: 0}
        unobservable:
          type: array
          items: {type: string}

    PlanSummary:
      description: A plan as GET /v1/plans lists it. Open to more keys.
      type: object
      required: [name, description, source, steps, duration_s, triads, observability]
      properties:
        name: {type: string}
        description: {type: string}
        source: {type: string, description: The file the plan was read from.}
        steps: {type: integer, minimum: 0}
        duration_s: {type: number, minimum: 0, description: Planned duration, s.}
        triads:
          description: The triads the plan calibrates (`accelerometer`, `gyroscope`).
          type: array
          items: {type: string}
        observability:
          description: By triad name (each of `triads`), what the plan's positions resolve.
          type: object
          additionalProperties: {$ref: '#/components/schemas/Observability'}

    PlanParseError:
      description: A plan file of plans_dirs that does not parse.
      type: object
      required: [name, source, error]
      properties:
        name: {type: string}
        source: {type: string}
        error: {type: string}

    PlanDetail:
      description: A plan's summary and its planned steps (angles in degrees). Open to more keys.
      allOf:
        - {$ref: '#/components/schemas/PlanSummary'}
      required: [positions]
      properties:
        positions:
          description: >-
            The planned angles of every step, in step order (degrees, by axis; the exact shape
            of an entry may grow, so any JSON value is accepted).
          type: array
