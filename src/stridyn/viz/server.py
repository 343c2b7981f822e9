"""A meshcat server that listens on 127.0.0.1 unless told otherwise, and answers only its own names.

meshcat 0.3.2's ``meshcat-server`` binds its web server (tornado ``app.listen(port)``) to **all
interfaces** and offers no option to change that, so anyone on the network could watch and, through
the websocket, inject commands. :class:`MeshcatServer` starts the same bridge in a subprocess
(``python -m stridyn.viz.server``) with the web server bound to ``host`` (default ``127.0.0.1``)
and the ZeroMQ command socket always bound to ``127.0.0.1`` (only the local Python client uses it).

Binding beyond loopback (``0.0.0.0``, a LAN address) is allowed but warned about
(:class:`NetworkExposureWarning`), and the URL given is one a browser can open (this machine's
address, not ``http://0.0.0.0:7000``). Every HTTP and websocket request must name the server by one of
its own names in ``Host`` (and ``Origin``, when a browser sends one): a web page on ``evil.example``
whose DNS name was re-pointed at 127.0.0.1 (DNS rebinding) gets 403, not the scene.
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import re
import selectors
import subprocess
import sys
import tempfile
import threading
import time
import warnings

from stridyn.errors import InputError, ServerError

#: Address the web server binds to unless the user passes another one explicitly.
DEFAULT_HOST = "127.0.0.1"
_ZMQ_HOST = "127.0.0.1"
_START_TIMEOUT = 30.0  # [s] a cold Python start on a busy 2-core machine


_WILDCARDS = ("0.0.0.0", "::", "")
_LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")


class NetworkExposureWarning(UserWarning):
    """The viewer listens beyond this machine: whoever reaches the port sees the scene and can send it
    commands through the websocket."""


def is_loopback(host: str) -> bool:
    """True when ``host`` (an address or a name) reaches this machine only (127.0.0.0/8, ::1, localhost)."""
    import socket

    bare = host.strip("[]").lower()
    if bare in _WILDCARDS:
        return False
    try:
        return ipaddress.ip_address(bare).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(bare, 0, type=socket.SOCK_STREAM)
    except socket.gaierror:
        return False
    return bool(infos) and all(ipaddress.ip_address(i[4][0].split("%")[0]).is_loopback for i in infos)


def _primary_address() -> str | None:
    """This machine's address on its default route (a routing lookup: nothing is sent)."""
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.connect(("192.0.2.1", 9))  # TEST-NET-1: never routed, only selects the interface
            ip = probe.getsockname()[0]
        except OSError:
            return None
    return None if ip.startswith("127.") or ip == "0.0.0.0" else ip


def browser_host(host: str) -> str:
    """The host a browser should use for a server bound to ``host``: for a wildcard, this machine's
    address (or its name), never ``0.0.0.0``."""
    import socket

    if host.strip("[]") in _WILDCARDS:
        return _primary_address() or socket.gethostname() or "127.0.0.1"
    return host


def allowed_hosts(host: str, extra: tuple[str, ...] = ()) -> frozenset[str]:
    """The names a request's ``Host`` / ``Origin`` may carry for a server bound to ``host``: ``host``
    itself, the loopback names when it is loopback or a wildcard, and for a wildcard this machine's
    name and addresses; plus ``extra`` (lower case, without brackets or port)."""
    import socket

    bare = host.strip("[]").lower()
    names = {bare, *(e.strip("[]").lower() for e in extra)}
    if bare in _WILDCARDS or is_loopback(bare):
        names.update(_LOOPBACK_NAMES)
    if bare in _WILDCARDS:
        for name in {socket.gethostname(), socket.getfqdn()} - {""}:
            names.add(name.lower())
            try:
                names.update(i[4][0].split("%")[0] for i in socket.getaddrinfo(name, 0, type=socket.SOCK_STREAM))
            except socket.gaierror:
                pass
        names.add(_primary_address() or "127.0.0.1")
    return frozenset(names - set(_WILDCARDS))


def _drain(stream) -> None:
    try:
        for _ in iter(stream.readline, b""):
            pass
    except (OSError, ValueError):  # closed under us at shutdown
        pass


def _check_host(host: str) -> str:
    if not isinstance(host, str) or not re.fullmatch(r"[A-Za-z0-9.:\-\[\]]+", host or ""):
        raise InputError(f"host must be an IP address or host name, got {host!r}", host)
    return host


def check_host_is_local(host: str) -> str:
    """``host`` if the server can listen on it: an address (or a name resolving to one) of this
    machine, or a wildcard (``0.0.0.0``, ``::``). Tried by binding a throw-away socket to an
    ephemeral port (nothing listens, nothing is sent).

    Raises:
        InputError: malformed, not resolvable, or not an address of this machine (the message says
            so, instead of the server's later "no free port").
    """
    import errno
    import socket

    host = _check_host(host)
    bare = host.strip("[]")
    try:
        infos = socket.getaddrinfo(bare, 0, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError(f"host {host!r} does not resolve to an address: {exc.strerror}", host) from None
    last = None
    for family, kind, proto, _, addr in infos:
        with socket.socket(family, kind, proto) as probe:
            try:
                probe.bind(addr[:2] if family == socket.AF_INET else addr)
                return host
            except OSError as exc:
                last = exc
    if last is not None and last.errno in (errno.EADDRNOTAVAIL, errno.EAFNOSUPPORT):
        raise InputError(f"{bare} is not an address of this machine: the server can only listen on one of its "
                         "own interfaces (127.0.0.1 for this machine only, 0.0.0.0 for all of them)", host)
    raise InputError(f"cannot listen on {host!r}: {last.strerror if last else 'no address'}", host)


def _check_port(port: int | None) -> int | None:
    if port is None:
        return None
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port < 65536:
        raise InputError(f"port must be an integer in 0..65535 (0: one the system picks), got {port!r}", port)
    return port


class MeshcatServer:
    """A meshcat ZMQ/websocket bridge in a subprocess, bound to ``host``.

    Use as a context manager, or call :meth:`close`. :meth:`visualizer` returns a
    ``meshcat.Visualizer`` connected to it.

    Args:
        host: interface the web server listens on (default ``127.0.0.1``: this machine only).
            Pass ``"0.0.0.0"`` explicitly to share the view on the network (a
            :class:`NetworkExposureWarning` says so).
        port: web server port; ``None`` picks the first free one from 7000 (meshcat's default), 0 one
            the system picks.
        allow_hosts: further names the server may be reached by (``Host`` / ``Origin`` of a request),
            e.g. a DNS name of this machine the server cannot know; requests naming any other host get 403.

    Attributes:
        web_url: URL of the viewer page a browser can open, e.g. ``http://127.0.0.1:7000/static/``
            (for a wildcard host, this machine's address).
        zmq_url: ZeroMQ URL the Python client sends commands to (always on 127.0.0.1).
        host, port: where the web server listens.

    Raises:
        InputError: ``host`` or ``port`` is malformed, or ``host`` is not an address of this machine.
        ServerError: the server did not start (port in use, address not available); the message
            carries the server's own error output.
    """

    def __init__(self, host: str = DEFAULT_HOST, port: int | None = None, *, allow_hosts: tuple[str, ...] = ()):
        self.host = check_host_is_local(host)
        self.port = _check_port(port)
        extra = tuple(_check_host(h) for h in allow_hosts)
        args = [sys.executable, "-u", "-m", "stridyn.viz.server", "--host", self.host, "--parent-pid", str(os.getpid())]
        if self.port is not None:
            args += ["--port", str(self.port)]
        for name in extra:
            args += ["--allow-host", name]
        # stderr to a file, not a pipe: meshcat logs every websocket (re)connection there, and a pipe
        # nobody reads would fill up and freeze the server during a long session
        self._log = tempfile.TemporaryFile()
        self._proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=self._log, stdin=subprocess.DEVNULL,
                                      bufsize=0,  # unbuffered: select() must see what readline() has not read
                                      start_new_session=True, env=dict(os.environ))
        self.zmq_url = self.web_url = ""
        deadline = time.monotonic() + _START_TIMEOUT
        with selectors.DefaultSelector() as sel:
            sel.register(self._proc.stdout, selectors.EVENT_READ)
            while not (self.zmq_url and self.web_url):
                if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
                    self.close()
                    raise ServerError(f"meshcat server on {self.host}:{self.port or 'auto'} did not start "
                                      f"within {_START_TIMEOUT:.0f} s", self.port)
                line = self._proc.stdout.readline().decode("utf-8", "replace").strip()
                if line.startswith("zmq_url="):
                    self.zmq_url = line.partition("=")[2]
                elif line.startswith("web_url="):
                    self.web_url = line.partition("=")[2]
                elif not line and self._proc.poll() is not None:
                    err = self._server_log().strip().splitlines()
                    self.close()
                    raise ServerError(f"meshcat server on {self.host}:{self.port or 'auto'} exited with status "
                                      f"{self._proc.returncode}: {err[-1] if err else 'no output'}", self.port)
        self.port = int(self.web_url.rsplit(":", 1)[1].split("/")[0])
        if not is_loopback(self.host):
            warnings.warn(f"the meshcat server listens on {self.host}, beyond this machine: whoever reaches "
                          f"{self.web_url} sees the scene and can send it commands (host='127.0.0.1' keeps it "
                          "local)", NetworkExposureWarning, stacklevel=2)
        # meshcat may still print to stdout (errors in its websocket handler): keep draining it
        threading.Thread(target=_drain, args=(self._proc.stdout,), daemon=True).start()

    def _server_log(self) -> str:
        self._log.seek(0)
        return self._log.read().decode("utf-8", "replace")

    @property
    def pid(self) -> int:
        """Process id of the server subprocess."""
        return self._proc.pid

    def running(self) -> bool:
        """True while the server subprocess is alive."""
        return self._proc.poll() is None

    def visualizer(self):
        """A ``meshcat.Visualizer`` sending its commands to this server."""
        import meshcat

        return meshcat.Visualizer(zmq_url=self.zmq_url)

    def close(self) -> None:
        """Stop the server subprocess (idempotent)."""
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        if self._proc.stdout is not None:
            self._proc.stdout.close()
        self._log.close()

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # a forgotten server must not outlive its owner
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass


def _bridge_class():
    """meshcat's bridge with the web server bound to one interface, ZeroMQ to localhost, and every
    request's Host / Origin checked against the server's own names."""
    from urllib.parse import urlsplit

    import tornado.web
    from meshcat.servers.zmqserver import (VIEWER_HTML, VIEWER_ROOT, StaticFileHandlerNoCache, WebSocketHandler,
                                           ZMQWebSocketBridge)
    from tornado.httputil import split_host_and_port

    def named_host(value: str) -> str:
        return split_host_and_port(value.lower())[0].strip("[]")

    class HostChecked:
        """Refuse (403) a request whose Host, or Origin when present, is not one of the server's names."""

        def prepare(self):
            allowed = self.settings["allowed_hosts"]
            origin = self.request.headers.get("Origin")
            if named_host(self.request.host or "") not in allowed or (
                    origin is not None and (urlsplit(origin).hostname or "") not in allowed):
                raise tornado.web.HTTPError(403, "host or origin not allowed")
            return super().prepare()

    class CheckedStatic(HostChecked, StaticFileHandlerNoCache):
        pass

    class CheckedWebSocket(HostChecked, WebSocketHandler):
        def check_origin(self, origin: str) -> bool:
            return (urlsplit(origin).hostname or "") in self.settings["allowed_hosts"]

    class BoundBridge(ZMQWebSocketBridge):
        def __init__(self, web_host: str, port: int | None, extra_hosts: tuple[str, ...] = ()):
            self._web_host = web_host
            self._allowed = allowed_hosts(web_host, extra_hosts)
            self._servers = []
            super().__init__(host=_ZMQ_HOST, port=port)  # host= is used for the ZeroMQ URL
            if self.fileserver_port == 0:  # the system picked it
                self.fileserver_port = next(iter(self._servers[0]._sockets.values())).getsockname()[1]
            self.web_url = f"http://{_bracketed(browser_host(web_host))}:{self.fileserver_port}/static/"

        def make_app(self):
            app = tornado.web.Application([
                (r"/static/(.*)", CheckedStatic, {"path": VIEWER_ROOT, "default_filename": VIEWER_HTML}),
                (r"/", CheckedWebSocket, {"bridge": self}),
            ], allowed_hosts=self._allowed)
            web_host, plain_listen, servers = self._web_host, app.listen, self._servers

            def listen(port, address="", **kwargs):  # meshcat calls listen(port): all interfaces
                servers.append(plain_listen(port, address=web_host, **kwargs))
                return servers[-1]

            app.listen = listen
            return app

    return BoundBridge


def _bracketed(host: str) -> str:
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


def main(argv: list[str] | None = None) -> None:
    """Run the bridge in the foreground (what :class:`MeshcatServer` starts)."""
    import signal

    parser = argparse.ArgumentParser(prog="python -m stridyn.viz.server")
    parser.add_argument("--host", default=DEFAULT_HOST)
    parser.add_argument("--port", type=int, default=None)
    parser.add_argument("--parent-pid", type=int, default=0, help="exit when this process is gone")
    parser.add_argument("--allow-host", action="append", default=[], help="another name of this server")
    args = parser.parse_args(argv)
    bridge = _bridge_class()(_check_host(args.host), _check_port(args.port),
                             tuple(_check_host(h) for h in args.allow_host))
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    if args.parent_pid:  # the owner died without closing us (SIGKILL, crash): do not linger as an orphan
        import tornado.ioloop

        def check_parent():
            if os.getppid() != args.parent_pid:
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(check_parent, 1000).start()
    try:
        bridge.run()
    except (KeyboardInterrupt, SystemExit):
        pass


if __name__ == "__main__":
    main()
