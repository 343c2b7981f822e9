"""The viewer is local unless asked, says so when it is not, and answers only requests naming it.

Served on loopback with a port the system picks; requests are raw HTTP on 127.0.0.1 with crafted
``Host`` / ``Origin`` headers, as a page on a DNS-rebound name (``evil.example`` pointed at 127.0.0.1)
would send them. Only the local interface is used."""

from __future__ import annotations

import http.client
import ipaddress
import subprocess
import sys
from urllib.parse import urlsplit

import pytest

from stridyn.viz import server as srv
from stridyn.viz.server import MeshcatServer, NetworkExposureWarning

UPGRADE = {"Upgrade": "websocket", "Connection": "Upgrade", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
           "Sec-WebSocket-Version": "13"}


def status(port: int, path: str, host: str, origin: str | None = None, websocket: bool = False) -> int:
    """The status a GET on 127.0.0.1:port answers with these Host / Origin headers."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
    headers = {"Host": host, **({"Origin": origin} if origin else {}), **(UPGRADE if websocket else {})}
    try:
        conn.request("GET", path, headers=headers)
        return conn.getresponse().status
    finally:
        conn.close()


@pytest.fixture(scope="module")
def local():
    with MeshcatServer(port=0) as server:
        yield server


def test_the_page_is_served_to_its_own_names_only(local):
    p = local.port
    assert status(p, "/static/", f"127.0.0.1:{p}") == 200
    assert status(p, "/static/", f"localhost:{p}") == 200
    assert status(p, "/static/", f"evil.example:{p}") == 403
    assert status(p, "/static/", f"127.0.0.1:{p}", origin=f"http://evil.example:{p}") == 403


def test_the_websocket_refuses_a_dns_rebinding_pair_and_a_foreign_origin(local):
    p = local.port
    assert status(p, "/", f"127.0.0.1:{p}", origin=f"http://127.0.0.1:{p}", websocket=True) == 101
    assert status(p, "/", f"evil.example:{p}", origin=f"http://evil.example:{p}", websocket=True) == 403
    assert status(p, "/", f"127.0.0.1:{p}", origin=f"http://evil.example:{p}", websocket=True) == 403


def test_a_system_picked_port_is_the_one_in_the_url(local):
    assert local.web_url == f"http://127.0.0.1:{local.port}/static/" and local.port > 0


def test_an_extra_allowed_name_is_answered():
    with MeshcatServer(port=0, allow_hosts=("viewer.lab",)) as server:
        assert status(server.port, "/static/", f"viewer.lab:{server.port}") == 200
        assert status(server.port, "/static/", f"other.lab:{server.port}") == 403


def test_binding_beyond_loopback_warns_and_gives_a_url_a_browser_can_open():
    with pytest.warns(NetworkExposureWarning, match="0.0.0.0, beyond this machine"):
        server = MeshcatServer(host="0.0.0.0", port=0)
    with server:
        host = urlsplit(server.web_url).hostname
        assert host != "0.0.0.0" and host in srv.allowed_hosts("0.0.0.0")
        try:
            assert not ipaddress.ip_address(host).is_unspecified
        except ValueError:  # a host name: it must resolve
            import socket

            assert socket.getaddrinfo(host, server.port)
        assert status(server.port, "/static/", f"127.0.0.1:{server.port}") == 200
        assert status(server.port, "/static/", f"evil.example:{server.port}") == 403


def test_loopback_is_not_warned_about():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", NetworkExposureWarning)
        with MeshcatServer(port=0) as server:
            assert server.running()


@pytest.mark.parametrize("host, loopback", [("127.0.0.1", True), ("127.0.0.2", True), ("::1", True),
                                            ("localhost", True), ("0.0.0.0", False), ("::", False),
                                            ("192.0.2.7", False)])
def test_is_loopback(host, loopback):
    assert srv.is_loopback(host) is loopback


def test_cli_view_on_all_interfaces_warns_in_one_line_and_prints_a_usable_url():
    proc = subprocess.Popen([sys.executable, "-m", "stridyn", "view", "wright", "--no-browser", "--no-animation",
                             "--host", "0.0.0.0", "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL, text=True)
    try:
        lines = [proc.stdout.readline(), proc.stdout.readline()]
        url = next(line.split()[2] for line in lines if line.startswith("serving at"))
        assert urlsplit(url).hostname != "0.0.0.0"
        proc.terminate()
        proc.wait(timeout=30)
        err = proc.stderr.read()
        assert "warning: the meshcat server listens on 0.0.0.0, beyond this machine" in err
        assert "NetworkExposureWarning" not in err  # the plain line, not Python's warning format
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
