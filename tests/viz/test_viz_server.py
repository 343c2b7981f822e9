"""The meshcat server listens on 127.0.0.1 unless a host is passed explicitly.

The listening address is read from the kernel (``/proc/net/tcp``), not from what the server says,
and a connection to the machine's non-loopback address must be refused.
"""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import pytest

from stridyn.errors import InputError
from stridyn.viz.server import MeshcatServer, ServerError

LISTEN = "0A"


def listening_addresses(port: int) -> set[str]:
    """IPv4 addresses (dotted) with a socket in LISTEN state on ``port``, from /proc/net/tcp."""
    out = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        local, state = fields[1], fields[3]
        hex_ip, hex_port = local.split(":")
        if state == LISTEN and int(hex_port, 16) == port:
            out.add(socket.inet_ntoa(bytes.fromhex(hex_ip)[::-1]))
    return out


def non_loopback_ipv4() -> str | None:
    """An IPv4 address of this machine that is not 127.x (routing lookup, nothing sent)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.123", 9))  # TEST-NET-1: never routed, only selects the interface
            ip = s.getsockname()[0]
        except OSError:
            return None
    return None if ip.startswith("127.") or ip == "0.0.0.0" else ip


def can_connect(host: str, port: int) -> bool:
    try:
        with socket.create_connection((host, port), timeout=2):
            return True
    except OSError:
        return False


def _alive(pid: int) -> bool:
    """The process exists and is not a zombie waiting to be reaped."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _zmq_port(server: MeshcatServer) -> int:
    return int(server.zmq_url.rsplit(":", 1)[1])


def test_default_binds_loopback_only():
    with MeshcatServer() as server:
        assert server.web_url == f"http://127.0.0.1:{server.port}/static/"
        assert listening_addresses(server.port) == {"127.0.0.1"}
        assert listening_addresses(_zmq_port(server)) == {"127.0.0.1"}
        assert can_connect("127.0.0.1", server.port)
        other = non_loopback_ipv4()
        if other is not None:
            assert not can_connect(other, server.port), f"web server reachable on {other}"
            assert not can_connect(other, _zmq_port(server)), f"command socket reachable on {other}"


def test_explicit_host_is_honoured_and_commands_stay_local():
    from stridyn.viz.server import NetworkExposureWarning

    with pytest.warns(NetworkExposureWarning), MeshcatServer(host="0.0.0.0") as server:
        assert listening_addresses(server.port) == {"0.0.0.0"}
        assert listening_addresses(_zmq_port(server)) == {"127.0.0.1"}  # only the local client sends


def test_server_logs_do_not_go_to_an_unread_pipe():
    """meshcat logs every websocket connection to stderr; an unread pipe would fill and freeze it."""
    import os

    with MeshcatServer() as server:
        assert not os.readlink(f"/proc/{server.pid}/fd/2").startswith("pipe:")
        for _ in range(3):  # connections get logged; the server keeps answering
            assert can_connect("127.0.0.1", server.port)
        assert server.running()


def test_close_stops_the_process_and_frees_the_port():
    server = MeshcatServer()
    pid, port = server.pid, server.port
    server.close()
    assert not server.running()
    assert listening_addresses(port) == set()
    assert not _alive(pid)


def test_port_in_use_is_a_clear_error():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        with pytest.raises(ServerError, match=str(port)):
            MeshcatServer(port=port)


@pytest.mark.parametrize("host", ["", "bad host", "a;b"])
def test_malformed_host_rejected(host):
    with pytest.raises(InputError, match="host"):
        MeshcatServer(host=host)


def test_cli_view_serves_on_loopback_until_sigterm(tmp_path):
    """``stridyn view wright --no-browser`` prints its URL, serves on 127.0.0.1 and stops on SIGTERM."""
    proc = subprocess.Popen([sys.executable, "-m", "stridyn", "view", "wright", "--no-browser"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    try:
        lines = [proc.stdout.readline(), proc.stdout.readline()]
        url = next(line.split()[2] for line in lines if line.startswith("serving at"))
        port = int(url.split(":")[2].split("/")[0])
        assert url.startswith("http://127.0.0.1:")
        assert listening_addresses(port) == {"127.0.0.1"}
        assert proc.poll() is None  # still serving: stdin closed does not stop it
        proc.terminate()
        assert proc.wait(timeout=20) == 0
        assert listening_addresses(port) == set()  # the server went down with it
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_server_exits_when_its_owner_is_killed():
    """A SIGKILLed owner cannot close its server; the server notices and exits (no orphan on the port)."""
    import time

    code = ("from stridyn.viz.server import MeshcatServer; s = MeshcatServer(); "
            "print(s.pid, s.port, flush=True); import time; time.sleep(60)")
    owner = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        pid, port = map(int, owner.stdout.readline().split())
        assert listening_addresses(port) == {"127.0.0.1"}
        owner.kill()
        owner.wait()
        deadline = time.monotonic() + 15
        while _alive(pid):
            assert time.monotonic() < deadline, f"server {pid} outlived its owner"
            time.sleep(0.2)
        assert listening_addresses(port) == set()
    finally:
        if owner.poll() is None:
            owner.kill()
