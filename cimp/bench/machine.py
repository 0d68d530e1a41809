"""The machine and library versions recorded beside every benchmark figure."""

from __future__ import annotations

import os
import platform


def machine_info() -> dict:
    """CPU model, core count, OS, Python and the versions of casadi, IPOPT and pinocchio."""
    import casadi
    import pinocchio

    cpu = platform.processor() or ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "ipopt": ipopt_version(),
        "pinocchio": pinocchio.__version__,
    }


def ipopt_version() -> str:
    """IPOPT's version as reported by the library casadi loads (or a note if unknown)."""
    import casadi

    try:
        import ctypes
        import glob

        lib = glob.glob(os.path.join(os.path.dirname(casadi.__file__), "libipopt*.so*"))
        if lib:
            handle = ctypes.CDLL(lib[0])
            fn = handle.GetIpoptVersion
            major, minor, rel = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
            fn(ctypes.byref(major), ctypes.byref(minor), ctypes.byref(rel))
            return f"{major.value}.{minor.value}.{rel.value}"
    except (OSError, AttributeError):
        pass
    return f"bundled with casadi {casadi.__version__}"


def cpu_counters() -> dict | None:
    """The machine's summed CPU time counters from ``/proc/stat`` (seconds), or ``None``
    where there is no such file."""
    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
    except OSError:
        return None
    names = ["user", "nice", "system", "idle", "iowait", "irq", "softirq", "steal"]
    tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
    return {n: int(v) / tick for n, v in zip(names, fields[1:])}


def cpu_share(before: dict | None, after: dict | None = None) -> dict | None:
    """How the machine's CPU time went between two :func:`cpu_counters` readings (the
    second one now by default): ``busy``, ``idle`` and ``steal`` as fractions of the
    total. ``steal`` is the time the hypervisor of a virtual machine gave its cores to
    someone else: a benchmark run while it is high was measured on a slower machine."""
    after = after if after is not None else cpu_counters()
    if before is None or after is None:
        return None
    d = {k: after[k] - before[k] for k in before}
    total = sum(d.values()) or 1.0
    idle = d["idle"] + d["iowait"]
    return {
        "seconds": total,
        "busy": (total - idle - d["steal"]) / total,
        "idle": idle / total,
        "steal": d["steal"] / total,
    }
