"""The paper's Table I as a script:
``python benchmarks/table1.py --out DIR [--repeats N] [--quick]``.

Same code as ``cimp bench table1`` (cimp.bench.table1).
"""

import argparse

from cimp.bench.table1 import main

if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", required=True)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--tasks", nargs="+", default=None)
    p.add_argument("--recipes", nargs="+", default=None)
    a = p.parse_args()
    main(a.out, repeats=a.repeats, quick=a.quick, tasks=a.tasks, recipes=a.recipes)
