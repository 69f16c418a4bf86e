"""The local Dask cluster of a sweep prints nothing when another cluster holds
distributed's default HTTP port 8787 (audit 14: "Port 8787 is already in use. Perhaps you
already have a cluster running?" reached stderr under -q)."""

import socket
import warnings

import pytest

pytest.importorskip("distributed")


def test_a_held_port_8787_gives_no_warning_and_the_server_stays_local():
    from hymac.studies.sweep import _client

    holder = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        holder.bind(("0.0.0.0", 8787))
        holder.listen(1)
    except OSError:
        pass                        # held by some other process already: the same clash
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            client, cluster = _client("local", 1)
            try:
                http = cluster.scheduler.http_server
                port, address = http.port, http.address
                assert client.submit(sum, [1, 2]).result(timeout=60) == 3
            finally:
                client.close()
                cluster.close()
    finally:
        holder.close()
    assert not [w for w in caught if "already in use" in str(w.message)]
    assert port != 8787 and address == "127.0.0.1"
