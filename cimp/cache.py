"""``cimp cache info|clear``: the on-disk cache of compiled NLP functions
(:mod:`cimp.core.compiled`) and of cimp's LDLᵀ library for IPOPT (:mod:`cimp.solvers.ldl`)."""

from __future__ import annotations


def add_parsers(sub) -> None:
    """Register the ``cache`` subcommand."""
    c = sub.add_parser("cache", help="the cache of compiled NLP functions")
    csub = c.add_subparsers(dest="cache", required=True)
    i = csub.add_parser("info", help="where the cache is and what it holds")
    i.add_argument("--json", action="store_true", help="print JSON")
    i.set_defaults(fn=_cmd_info)
    k = csub.add_parser("clear", help="remove every cached library")
    k.set_defaults(fn=_cmd_clear)


def info() -> dict:
    """The cache folder, the compiler found, and the cached libraries with their sizes."""
    from cimp.core import compiled
    from cimp.solvers import ldl

    entries = compiled.entries()
    return {
        "cache_dir": str(compiled.cache_dir()),
        "compiler": compiled.compiler(),
        "libraries": len(entries),
        "bytes": sum(e["size"] for e in entries),
        "entries": entries,
        "pending": compiled.pending(),
        "ldl": ldl.entries(),
    }


def _cmd_info(args) -> int:
    import json

    s = info()
    if args.json:
        print(json.dumps(s, indent=1))
        return 0
    print(f"cache: {s['cache_dir']} ($CIMP_CACHE_DIR)")
    print(f"compiler: {s['compiler'] or 'none found (NLP functions are not compiled)'}")
    print(f"{s['libraries']} compiled NLP libraries, {s['bytes'] / 1e6:.1f} MB")
    for e in s["entries"]:
        print(f"  {e['path']}  {e['size'] / 1e6:.1f} MB")
    if s["pending"]:
        print(f"{s['pending']} being compiled in the background")
    for e in s["ldl"]:
        print(f"linear_solver ldl: {e['path']}  {e['size'] / 1e3:.0f} kB")
    return 0


def _cmd_clear(args) -> int:
    from cimp.core import compiled
    from cimp.solvers import ldl

    n = compiled.clear()
    m = ldl.clear()
    print(f"removed {n} compiled NLP libraries and {m} LDL libraries from {compiled.cache_dir()}")
    return 0
