"""Xacro is a program: expand a user's .xacro in a child process under a time and a memory limit.

A ``.xacro`` file runs Python while it expands (``${...}`` expressions with builtins, ``$(eval ...)``,
``load_yaml``, ``$(env ...)``, macros that call macros): loading one is running its author's code, with
your rights. stridyn keeps evaluating Xacro (your own robots are written in it) but never in its own
process: :func:`expand` starts this file as a script (it imports nothing of stridyn), which sets
``RLIMIT_AS`` (memory) and ``RLIMIT_CPU`` on itself, expands, and prints the URDF; the parent waits at
most ``timeout`` seconds. ``${python.len(python.str(9**9**9))}``, a macro bomb or a property that
doubles a string forty times end in a :class:`~stridyn.errors.DescriptionError` naming the limit,
not in a hang or a machine out of memory. The limits are not a sandbox against a hostile file: the
child can still read and write your files for as long as it runs. Plain URDF input runs nothing.

Limits: ``timeout`` [s] (default :data:`TIMEOUT`, or the ``STRIDYN_XACRO_TIMEOUT`` environment variable)
and ``memory`` [MiB] (default :data:`MEMORY_MIB`, or ``STRIDYN_XACRO_MEMORY_MIB``). Where the platform has
no ``resource`` module (Windows) only the time limit applies.
"""

from __future__ import annotations

import json
import os
import sys

#: Default wall-clock limit [s] of one expansion (a cold child on a busy machine starts in ~1 s).
TIMEOUT = 30.0
#: Default address-space limit [MiB] of the child (Python and xacro take ~60 MiB of it).
MEMORY_MIB = 1024
_MEMORY_EXIT = 3  # the child's exit status for MemoryError


def limits(timeout: float | None = None, memory_mib: float | None = None) -> tuple[float, float]:
    """The limits to apply: the arguments, else the environment, else the defaults.

    Raises:
        InputError: a limit that is not a positive number (the message names it).
    """
    from stridyn.errors import InputError

    out = []
    for value, env, default, what in ((timeout, "STRIDYN_XACRO_TIMEOUT", TIMEOUT, "timeout [s]"),
                                      (memory_mib, "STRIDYN_XACRO_MEMORY_MIB", MEMORY_MIB, "memory [MiB]")):
        source = what
        if value is None and os.environ.get(env):
            value, source = os.environ[env], env
        if value is None:
            value = default
        try:
            number = float(value)
        except (TypeError, ValueError):
            number = float("nan")
        if isinstance(value, bool) or not number > 0 or number == float("inf"):
            raise InputError(f"the Xacro {source} limit must be a positive number, got {value!r}", value)
        out.append(number)
    return out[0], out[1]


def expand(path: str | os.PathLike, mappings: dict[str, str], *, timeout: float | None = None,
           memory_mib: float | None = None) -> str:
    """Expand the Xacro file ``path`` with ``<xacro:arg>`` values ``mappings`` in a child process.

    Args:
        path: the ``.xacro`` file.
        mappings: argument name -> value text.
        timeout: wall-clock limit [s] (default: ``STRIDYN_XACRO_TIMEOUT`` or :data:`TIMEOUT`).
        memory_mib: address-space limit [MiB] of the child (default: ``STRIDYN_XACRO_MEMORY_MIB`` or
            :data:`MEMORY_MIB`).

    Returns:
        The URDF text.

    Raises:
        DescriptionError: the expansion hit the time or the memory limit (the message says which).
        XacroArgumentError: xacro itself failed (its message included).
    """
    import subprocess
    from pathlib import Path

    from stridyn.errors import DescriptionError, XacroArgumentError

    timeout, memory_mib = limits(timeout, memory_mib)
    name = Path(path).name
    request = json.dumps({"path": str(path), "mappings": mappings, "memory": int(memory_mib * 2**20),
                          "cpu": int(timeout) + 2})
    hint = ("a .xacro file is a program (see docs/security.md); raise the limit with "
            "STRIDYN_XACRO_TIMEOUT / STRIDYN_XACRO_MEMORY_MIB if this file is yours and legitimately big")
    try:
        done = subprocess.run([sys.executable, __file__], input=request.encode(), capture_output=True,
                              timeout=timeout, env=dict(os.environ))
    except subprocess.TimeoutExpired:
        raise DescriptionError(f"expanding {name} hit the time limit of {timeout:g} s: {hint}", str(path)) from None
    err = done.stderr.decode("utf-8", "replace").strip()
    if done.returncode == 0:
        return done.stdout.decode("utf-8")
    if done.returncode == _MEMORY_EXIT or "MemoryError" in err or done.returncode in (-9, -11):
        raise DescriptionError(f"expanding {name} hit the memory limit of {memory_mib:g} MiB: {hint}", str(path))
    if done.returncode == -24:  # SIGXCPU: the CPU backstop, when the parent's wait did not end it first
        raise DescriptionError(f"expanding {name} hit the time limit of {timeout:g} s: {hint}", str(path))
    last = err.splitlines()[-1] if err else f"exit status {done.returncode}"
    raise XacroArgumentError(f"xacro failed on {name} with overrides {mappings}: {last}", mappings)


def expand_here(path: str | os.PathLike, mappings: dict[str, str]) -> str:
    """Expand in this process (trusted files: the bundled robots); what the child runs."""
    import xacro

    doc = xacro.parse(None, str(path))
    xacro.init_stacks(str(path))
    xacro.process_doc(doc, mappings=mappings)
    return doc.toprettyxml(indent="  ")


def _child() -> int:
    """Read the request on stdin, limit this process, expand, print the URDF."""
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != here]  # stridyn's modules are not xacro's
    request = json.loads(sys.stdin.read())
    try:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (request["memory"], request["memory"]))
        resource.setrlimit(resource.RLIMIT_CPU, (request["cpu"], request["cpu"] + 1))
    except (ImportError, ValueError, OSError):  # no resource module, or a hard limit already lower
        pass
    try:
        urdf = expand_here(request["path"], request["mappings"])
    except MemoryError:
        os.write(2, b"MemoryError\n")
        return _MEMORY_EXIT
    except RecursionError as exc:
        print(f"RecursionError: {exc} (a macro or property that expands itself?)", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - xacro raises XacroException, NameError, ...: report, exit 2
        if _caused_by(exc, MemoryError):  # xacro wraps it: "XacroException: when evaluating 's22+s22'"
            os.write(2, b"MemoryError\n")
            return _MEMORY_EXIT
        print(f"{type(exc).__name__}: {exc}".replace("\n", " "), file=sys.stderr)
        return 2
    sys.stdout.write(urdf)
    sys.stdout.flush()
    return 0


def _caused_by(exc: BaseException, kind: type) -> bool:
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, kind):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False


if __name__ == "__main__":
    sys.exit(_child())
