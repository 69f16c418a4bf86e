"""The design server's JSON bodies are input like a TOML file: the same nesting limit
(:data:`hymac.io.MAX_NESTING`), a size limit, finite numbers only; each refusal is a 4xx
answer naming the field, the value and the constraint, and the server goes on serving."""

import http.client
import json
import socket

import pytest

from hymac.io import MAX_NESTING

_JSON = {"Content-Type": "application/json"}


def _post(srv, body: bytes | str, path="/api/evaluate", headers=None):
    conn = http.client.HTTPConnection("127.0.0.1", srv.server_address[1], timeout=60)
    try:
        conn.request("POST", path, body=body, headers={**_JSON, **(headers or {})})
        r = conn.getresponse()
        return r.status, json.loads(r.read()), r.getheader("Connection")
    finally:
        conn.close()


def _raw(srv, head: str) -> tuple[int, dict, str]:
    """A request of only ``head`` (no body sent): the server must answer without reading."""
    with socket.create_connection(("127.0.0.1", srv.server_address[1]), timeout=60) as s:
        host = f"127.0.0.1:{srv.server_address[1]}"
        s.sendall(f"POST /api/evaluate HTTP/1.1\r\nHost: {host}\r\n"
                  f"Content-Type: application/json\r\n{head}\r\n\r\n".encode())
        data = b""
        while chunk := s.recv(65536):      # the server closes the connection after it
            data += chunk
    headers, _, body = data.partition(b"\r\n\r\n")
    return int(headers.split()[1]), json.loads(body), headers.decode()


def _nested(levels: int) -> str:
    return '{"motion": "rr", "note": ' + "[" * (levels - 1) + "]" * (levels - 1) + "}"


@pytest.mark.parametrize("body", ["[" * 1_000_000, "{\"a\": " * 100_000])
def test_a_body_nested_past_the_recursion_limit_is_a_400_not_a_dead_thread(serve, body):
    srv = serve()
    status, res, _ = _post(srv, body)
    assert status == 400 and not res["ok"]
    assert res["error"]["field"] == "body"
    assert res["error"]["constraint"] == (f"must nest objects and arrays at most "
                                          f"{MAX_NESTING} levels deep")
    assert f"{len(body):,} bytes" in res["error"]["message"]
    assert _post(srv, _nested(MAX_NESTING))[0] == 200          # and it goes on serving


def test_the_nesting_limit_is_the_toml_one_exactly(serve):
    srv = serve()
    status, res, _ = _post(srv, _nested(MAX_NESTING))
    assert status == 200 and res["ok"], res
    status, res, _ = _post(srv, _nested(MAX_NESTING + 1))
    assert status == 400 and "levels deep" in res["error"]["constraint"]


@pytest.mark.parametrize("number", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_a_body_with_a_non_finite_number_is_refused(serve, number):
    srv = serve()
    status, res, _ = _post(srv, '{"motion": "rr", "edit": {"period": %s}}' % number)
    assert status == 400 and res["error"]["field"] == "body"
    assert res["error"]["message"] == (f"body = {number!r}: must hold only finite numbers "
                                       "(JSON has no NaN or infinity)")


@pytest.mark.parametrize("body, says", [(b"\xff\xfe{", "must be UTF-8 text"),
                                        ('{"motion": ', "is not valid JSON: Expecting value"),
                                        ("1" * 5000, "an integer of more than 4,300 digits"),
                                        ("[1, 2]", "must be a JSON object")])
def test_a_body_that_is_not_a_json_object_names_why(serve, body, says):
    status, res, _ = _post(serve(), body)
    assert status == 400 and res["error"]["field"] == "body"
    assert says in res["error"]["message"]


def test_a_body_over_the_size_limit_is_refused_unread_and_the_connection_closed(serve):
    srv = serve()
    status, res, headers = _raw(srv, "Content-Length: 2000000")
    assert status == 413 and "Connection: close" in headers
    assert res["error"]["message"] == ("body = '2,000,000 bytes': must be at most 1,048,576 "
                                       "bytes (1 MiB, far above any knot table)")
    for length in ("-5", "abc", "1e3", "\uff16"):
        status, res, headers = _raw(srv, f"Content-Length: {length}")
        assert status == 411 and res["error"]["field"] == "Content-Length", length
    assert _post(srv, _nested(3))[0] == 200
