#!/usr/bin/python3
"""docs/openapi.yaml against the real standd: the replies of a whole session validated against
the schema the document gives for their route and status.

    e2e_openapi.py --standd BUILD/daemon/standd --sim BUILD/sim_stand/sim_stand --source SRC

standd runs against sim_stand on a TCP listener with a token (so that 401 and the open health
probes are real), a short accelerometer plan runs to `done`, and every reply on the way — the
health probes, the stand, plans, sessions, the event stream, the result, positions.csv, the
samples, /metrics, the reset, and the refusals (400 invalid id and bad bodies, 401, 404, 405,
409) — is checked: its status is listed for the operation, its Content-Type is the documented
media type, its required headers are there, and a JSON body validates (Draft 2020-12, the
document's `#/components/...` references resolved in the document itself). GET
/v1/openapi.json must be docs/openapi.yaml. Exit 0 = pass; a failed check raises and says why.
"""

import argparse
import http.client
import json
import os
import sys
import tempfile
import threading

import jsonschema
import yaml
from jsonschema import Draft202012Validator

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import e2e_hardening as hard  # noqa: E402  (Standd on TCP, tcp_config, quick_plan, fast_sim_text)
import e2e_standd as base  # noqa: E402  (Sim)

DOC = None
RESOLVER = None
CHECKED = []  # (method, template, status) of every reply validated


# ---------------------------------------------------------------- the document


def load_document(source):
    with open(os.path.join(source, "docs", "openapi.yaml"), encoding="utf-8") as f:
        return yaml.safe_load(f)


def deref(node):
    while isinstance(node, dict) and "$ref" in node:
        node = RESOLVER.resolve(node["$ref"])[1]
    return node


def validate(instance, schema, where):
    validator = Draft202012Validator(schema, resolver=RESOLVER)
    errors = sorted(validator.iter_errors(instance), key=lambda e: list(e.absolute_path))
    assert not errors, "%s: %d schema error(s); first at %s: %s\n  instance: %s" % (
        where, len(errors), "/".join(str(p) for p in errors[0].absolute_path) or "(top)",
        errors[0].message, json.dumps(instance)[:600])


def check_document_schemas(doc):
    """Every schema in the document is a valid Draft 2020-12 schema (the dialect of OAS 3.1)."""
    count = 0

    def walk(node):
        nonlocal count
        if isinstance(node, dict):
            for key, value in node.items():
                if key == "schema" and isinstance(value, dict):
                    Draft202012Validator.check_schema(value)
                    count += 1
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(doc["paths"])
    walk(doc["components"].get("responses", {}))
    walk(doc["components"].get("parameters", {}))
    for schema in doc["components"]["schemas"].values():
        Draft202012Validator.check_schema(schema)
        count += 1
    print("  %d schemas of the document are valid Draft 2020-12 schemas" % count)


def check_agreed_shapes():
    """The plans replies as agreed with the plans work, before this tree serves them: a plan, a
    plan that does not parse, and a plan's detail validate with a key added, and fail without a
    required key (so the schemas are open to growth but not empty)."""
    plan = {"name": "oa", "description": "", "source": "/etc/standd/plans/oa.toml", "steps": 2,
            "duration_s": 4.5, "triads": ["accelerometer"],
            "observability": {"accelerometer": {"rank": 9, "unobservable": []}}, "added": 1}
    broken = {"name": "broken", "source": "/etc/standd/plans/broken.toml",
              "error": "broken.toml:2: expected ']'"}
    detail = dict(plan, positions=[{"outer": 0, "inner": 30}, {"outer": 0, "inner": 150}])
    listing = DOC["paths"]["/v1/plans"]["get"]["responses"]["200"]["content"]
    listing = listing["application/json"]["schema"]
    one = {"$ref": "#/components/schemas/PlanDetail"}
    validate({"plans": [plan, broken]}, listing, "agreed GET /v1/plans")
    validate(detail, one, "agreed GET /v1/plans/{name}")
    validator = Draft202012Validator(one, resolver=RESOLVER)
    for key in ("positions", "observability", "duration_s"):
        assert not validator.is_valid({k: v for k, v in detail.items() if k != key}), key
    bad = dict(plan, observability={"accelerometer": {"rank": "9", "unobservable": []}})
    assert not Draft202012Validator(listing, resolver=RESOLVER).is_valid({"plans": [bad]})
    print("  the agreed plans shapes validate (and fail without a required key)")


def oas_meta_schema_check(doc):
    try:
        from openapi_spec_validator import validate_spec  # noqa: F401
    except ImportError:
        print("  note: no OpenAPI 3.1 meta-schema validator installed (Debian 12 ships no "
              "python3-openapi-spec-validator); the document's structure is checked by "
              "test_api's OpenApi tests instead")
        return
    validate_spec(doc)
    print("  the document validates against the OpenAPI 3.1 meta-schema")


# ---------------------------------------------------------------- HTTP


class Reply:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = headers
        self.body = body

    def header(self, name):
        return self.headers.get(name.lower())

    def json(self):
        return json.loads(self.body.decode())


def request(st, method, path, body=None, token=True, headers=None):
    conn = http.client.HTTPConnection("localhost", timeout=15)
    conn.sock = st.connect()
    hdrs = dict(headers or {})
    if token:
        hdrs["Authorization"] = "Bearer " + st.token
    if body is not None:
        hdrs["Content-Type"] = "application/json"
    conn.request(method, path, body=body, headers=hdrs)
    r = conn.getresponse()
    data = r.read()
    conn.close()
    return Reply(r.status, {k.lower(): v for k, v in r.getheaders()}, data)


def check_reply(reply, method, template, response=None):
    """reply against the response the document gives for template+method at reply.status (or
    against `response`, a response object, for replies no operation lists: 404 route, 405)."""
    where = "%s %s -> %d" % (method, template, reply.status)
    if response is None:
        op = DOC["paths"][template][method.lower()]
        assert str(reply.status) in op["responses"], "%s: status not described (%s)" % (
            where, sorted(op["responses"]))
        response = op["responses"][str(reply.status)]
    response = deref(response)
    media = (reply.header("Content-Type") or "").split(";")[0].strip()
    assert media in response["content"], "%s: Content-Type %r, described %s" % (
        where, reply.header("Content-Type"), sorted(response["content"]))
    for name, header in response.get("headers", {}).items():
        header = deref(header)
        if header.get("required"):
            value = reply.header(name)
            assert value is not None, "%s: no %s header" % (where, name)
            validate(value, header["schema"], where + " header " + name)
    schema = response["content"][media]["schema"]
    if media == "application/json":
        validate(reply.json(), schema, where)
    else:
        validate(reply.body.decode(errors="replace") if media.startswith("text/") else "",
                 schema, where)
    CHECKED.append((method, template, reply.status))
    return reply


def call(st, method, path, template, expect, body=None, token=True):
    reply = request(st, method, path, body=body, token=token)
    assert reply.status == expect, "%s %s: %d, expected %d: %s" % (
        method, path, reply.status, expect, reply.body[:300])
    return check_reply(reply, method, template)


def parse_sse(raw):
    events, current = [], {}
    for line in raw.decode().split("\n"):
        if line == "":
            if "data" in current:
                events.append(current)
            current = {}
        elif line.startswith(":"):
            continue
        else:
            field, _, value = line.partition(":")
            current[field] = value[1:] if value.startswith(" ") else value
    return events


class EventReader(threading.Thread):
    """Reads one event stream to its end (the server closes it after event `end`)."""

    def __init__(self, st, sid):
        super().__init__(daemon=True)
        self.st, self.sid = st, sid
        self.status, self.content_type, self.raw, self.error = None, None, b"", None

    def run(self):
        try:
            conn = http.client.HTTPConnection("localhost", timeout=120)
            conn.sock = self.st.connect()
            conn.sock.settimeout(120)
            conn.request("GET", "/v1/sessions/%s/events" % self.sid,
                         headers={"Authorization": "Bearer " + self.st.token})
            r = conn.getresponse()
            self.status, self.content_type = r.status, r.getheader("Content-Type")
            self.raw = r.read()
            conn.close()
        except Exception as e:  # reported by check_events on the main thread
            self.error = e


def check_events(reader, finished):
    reader.join(timeout=180)
    assert not reader.is_alive(), "the event stream did not end"
    assert reader.error is None, reader.error
    template = "/v1/sessions/{id}/events"
    op = DOC["paths"][template]["get"]
    assert reader.status == 200 and reader.content_type.split(";")[0] in \
        deref(op["responses"]["200"])["content"], (reader.status, reader.content_type)
    events = parse_sse(reader.raw)
    assert events and events[0].get("event") == "state" and events[-1].get("event") == "end", \
        [e.get("event") for e in events]
    schemas = {"state": "EventStateData", "step": "EventStepData", "end": "EventEndData"}
    for e in events:
        assert e.get("event") in schemas, "an event the document does not name: %s" % e
        validate(json.loads(e["data"]), {"$ref": "#/components/schemas/" + schemas[e["event"]]},
                 "event %s" % e["event"])
    steps = sum(1 for e in events if e["event"] == "step")
    ids = [e["id"] for e in events if "id" in e]
    # Every event carries its id (the session's sequence number) or, in a tree without the
    # resumable stream, none does; an id is what Last-Event-ID takes back, so it must fit that
    # header's schema, and the numbers rise.
    assert len(ids) in (0, len(events)), "%d of %d events have an id" % (len(ids), len(events))
    header = next(p for p in op["parameters"] if p["name"] == "Last-Event-ID")
    for i in ids:
        validate(i, header["schema"], "event id")
    # The first event (the state now, without Last-Event-ID) carries the id of the last logged
    # event — "the state as of event n" (docs/api.md) — so on a finished session it shares its
    # id with the `end` that follows; from there on the ids rise.
    assert all(int(a) < int(b) for a, b in zip(ids[1:], ids[2:])), ids
    assert len(ids) < 2 or int(ids[0]) <= int(ids[1]), ids
    if finished:
        assert steps == 0, steps
    else:
        assert steps >= 1, "no step event"
    print("  events: %d (%d step), %s ids; every data validates" % (
        len(events), steps, "with" if len(ids) == len(events) else "%d of them with" % len(ids)))
    CHECKED.append(("GET", template, 200))


# ---------------------------------------------------------------- the run


def check_plans(st):
    reply = request(st, "GET", "/v1/plans")
    if reply.status == 404 and b"no plans route" in reply.body:
        print("  note: GET /v1/plans answers 404 'no plans route' in this tree: plans not validated")
        return
    check_reply(reply, "GET", "/v1/plans")
    assert reply.status == 200, reply.body[:300]
    plans = reply.json()["plans"]
    names = [p["name"] for p in plans]
    assert "oa" in names and "broken" in names, names
    assert "error" in next(p for p in plans if p["name"] == "broken"), plans
    call(st, "GET", "/v1/plans/no-such-plan", "/v1/plans/{name}", 404)
    # A plan that does not parse: which refusal is the plans code's choice (422 or 404); the
    # document must list it and its body must validate either way.
    reply = request(st, "GET", "/v1/plans/broken")
    assert reply.status in (404, 422), (reply.status, reply.body[:300])
    check_reply(reply, "GET", "/v1/plans/{name}")
    detail = call(st, "GET", "/v1/plans/oa", "/v1/plans/{name}", 200).json()
    assert detail["name"] == "oa" and len(detail["positions"]) == detail["steps"], detail
    call(st, "GET", "/v1/plans/bad$name", "/v1/plans/{name}", 400)
    print("  plans: %d listed, list and one plan validate" % len(plans))


def check_refusals(st):
    sessions = "/v1/sessions"
    for body in ("", "{", "[1]", '{"plan": 3}', '{"plan": "oa", "dut": 1}',
                 '{"plan": "oa", "plan": "oa"}', '{"plan": "oa", "bogus": 1}'):
        reply = call(st, "POST", sessions, sessions, 400, body=body)
        if body == "{":
            assert "byte" in reply.json(), reply.body
        if body.startswith('{"plan": 3') or '"dut": 1' in body:
            assert "field" in reply.json(), reply.body
    call(st, "POST", sessions, sessions, 404, body='{"plan": "no-such-plan"}')
    call(st, "GET", "/v1/sessions/no-such-session", "/v1/sessions/{id}", 404)
    call(st, "GET", "/v1/sessions/bad$id", "/v1/sessions/{id}", 400)
    call(st, "GET", "/v1/sessions/bad$id/result", "/v1/sessions/{id}/result", 400)
    call(st, "GET", "/v1/sessions/no-such-session/events", "/v1/sessions/{id}/events", 404)
    call(st, "GET", sessions, sessions, 401, token=False)
    call(st, "GET", "/v1/openapi.json", "/v1/openapi.json", 401, token=False)
    call(st, "GET", "/v1/health/live", "/v1/health/live", 200, token=False)
    # No operation lists these two: they answer methods and paths the document does not have.
    for method, path, template in (("DELETE", sessions, sessions),
                                   ("PUT", "/v1/sessions/x/abort", "/v1/sessions/{id}/abort"),
                                   ("HEAD", "/v1/health/live", "/v1/health/live")):
        reply = request(st, method, path)
        assert reply.status == 405, (method, path, reply.status)
        if method != "HEAD":
            check_reply(reply, method, template, DOC["components"]["responses"]["MethodNotAllowed"])
        allowed = {m.upper() for m in DOC["paths"][template] if m != "parameters"}
        assert set(reply.header("Allow").split(", ")) == allowed, (reply.header("Allow"), allowed)
    reply = request(st, "GET", "/v1/no-such-route")
    assert reply.status == 404, reply.status
    check_reply(reply, "GET", "/v1/no-such-route", DOC["components"]["responses"]["NotFound"])


def run_session(st):
    sessions = "/v1/sessions"
    created = call(st, "POST", sessions, sessions, 201,
                   body=json.dumps({"plan": "oa", "dut": "SN-OPENAPI", "label": "openapi"})).json()
    sid = created["id"]
    reader = EventReader(st, sid)
    reader.start()
    call(st, "POST", sessions, sessions, 409, body='{"plan": "oa"}')
    call(st, "GET", "/v1/sessions/%s/result" % sid, "/v1/sessions/{id}/result", 409)
    call(st, "POST", "/v1/sessions/%s/confirm" % sid, "/v1/sessions/{id}/confirm", 409)
    call(st, "POST", "/v1/sessions/%s/resume" % sid, "/v1/sessions/{id}/resume", 409)
    call(st, "POST", "/v1/stand/reset", "/v1/stand/reset", 409)
    end = st.wait_end(sid, timeout_s=120)
    assert end["state"] == "done", end
    check_events(reader, finished=False)
    return sid


def check_finished(st, sid):
    session = "/v1/sessions/{id}"
    call(st, "GET", "/v1/sessions/" + sid, session, 200)
    listed = call(st, "GET", "/v1/sessions", "/v1/sessions", 200).json()["sessions"]
    assert any(s["id"] == sid for s in listed), listed
    result = call(st, "GET", "/v1/sessions/%s/result" % sid, session + "/result", 200).json()
    assert result["record"]["id"] == sid and result["accelerometer"].get("rank") == 9, result
    csv = call(st, "GET", "/v1/sessions/%s/positions.csv" % sid, session + "/positions.csv", 200)
    assert csv.body.decode().count("\n") >= 13, csv.body[:200]
    npy = call(st, "GET", "/v1/sessions/%s/samples/0.npy" % sid, session + "/samples/{n}.npy", 200)
    assert npy.body.startswith(b"\x93NUMPY"), npy.body[:10]
    call(st, "GET", "/v1/sessions/%s/samples/999.npy" % sid, session + "/samples/{n}.npy", 404)
    call(st, "POST", "/v1/sessions/%s/abort" % sid, session + "/abort", 409)
    reader = EventReader(st, sid)
    reader.start()
    check_events(reader, finished=True)


def case_session():
    with base.Sim(hard.fast_sim_text()) as sim:
        config, token_file = hard.tcp_config(sim, "openapi-e2e-token-0123456789\n", mode=0o600)
        with open(token_file) as f:
            token = f.read().strip()
        with hard.Standd(config, tcp_token=token) as st:
            served = call(st, "GET", "/v1/openapi.json", "/v1/openapi.json", 200).json()
            assert served == DOC, "GET /v1/openapi.json is not docs/openapi.yaml (rebuild standd?)"
            call(st, "GET", "/v1/health", "/v1/health", 200, token=False)
            call(st, "GET", "/v1/health/live", "/v1/health/live", 200)
            call(st, "GET", "/v1/stand", "/v1/stand", 200)
            call(st, "GET", "/metrics", "/metrics", 200)
            call(st, "POST", "/v1/stand/reset", "/v1/stand/reset", 200)
            call(st, "GET", "/v1/sessions", "/v1/sessions", 200)
            check_plans(st)
            check_refusals(st)
            sid = run_session(st)
            check_finished(st, sid)
            st.terminate()
    described = {(m.upper(), p) for p, item in DOC["paths"].items() for m in item
                 if m != "parameters"}
    covered = {(m, p) for m, p, _ in CHECKED if (m, p) in described}
    print("  %d replies validated; %d of %d operations covered; not covered: %s" % (
        len(CHECKED), len(covered), len(described), sorted(described - covered) or "none"))


def main():
    global DOC, RESOLVER
    p = argparse.ArgumentParser()
    p.add_argument("--standd", required=True)
    p.add_argument("--sim", required=True)
    p.add_argument("--source", required=True)
    args = p.parse_args()
    DOC = load_document(args.source)
    RESOLVER = jsonschema.RefResolver(base_uri="", referrer=DOC)
    check_document_schemas(DOC)
    check_agreed_shapes()
    oas_meta_schema_check(DOC)
    with tempfile.TemporaryDirectory(prefix="standd-openapi-") as tmp:
        base.ARGS = hard.ARGS = args
        base.TMP = hard.TMP = tmp
        os.makedirs(os.path.join(tmp, "plans"))
        hard.quick_plan("oa")
        base.write(os.path.join(tmp, "plans", "broken.toml"), "name = \"broken\"\n[[step]\n")
        case_session()
    print("ok openapi")


if __name__ == "__main__":
    main()
