"""The machine and library versions a benchmark ran on, recorded beside its numbers.

Absolute times mean little without the CPU, the core count and the BLAS that numpy calls; the
OpenBLAS environment variables are recorded too, since ``OPENBLAS_CORETYPE`` changes the kernel.
"""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _blas() -> list[dict]:
    """BLAS/LAPACK libraries in use: threadpoolctl's view if installed, else numpy's build config."""
    try:
        from threadpoolctl import threadpool_info

        return [{k: info.get(k) for k in ("internal_api", "version", "num_threads", "architecture", "filepath")}
                for info in threadpool_info()]
    except ImportError:
        pass
    try:
        import numpy as np

        deps = np.show_config(mode="dicts").get("Build Dependencies", {})
        return [{"internal_api": deps[k].get("name"), "version": deps[k].get("version"), "source": "numpy build"}
                for k in ("blas", "lapack") if k in deps]
    except Exception:  # noqa: BLE001 - best effort, older numpy
        return []


def machine_info() -> dict:
    """CPU model, cores, OS, Python, library versions, BLAS and OpenBLAS environment variables."""
    import numpy as np
    import pinocchio as pin

    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        usable = os.cpu_count()
    from stridyn import __version__

    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": usable,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "versions": {"stridyn": __version__, "numpy": np.__version__, "scipy": _version("scipy"),
                     "pinocchio": pin.__version__, "example-robot-data": _version("example-robot-data"),
                     "threadpoolctl": _version("threadpoolctl")},
        "blas": _blas(),
        "env": {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS",
                                           "OMP_NUM_THREADS", "MKL_NUM_THREADS") if k in os.environ},
    }
