"""A nonlinear program made of **named** blocks.

Variables, parameters and constraints are added in named blocks; a block of
variables may have one row per knot. Variables are stored *scaled*: a block with
``scale`` s holds x / s in the NLP, and :meth:`NLPBuilder.variable` returns the
physical expression ``s * x``. Constraint rows are divided by their ``scale``. The
builder produces an :class:`NLP`: casadi SX expressions, bounds, an initial guess,
and the index maps that let every consumer (solver diagnostics, warm starts, plan
reconstruction) speak of ``dynamics[23]`` rather than of row 1187.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np


@dataclass
class Block:
    """A named block of variables, parameters or constraints.

    ``rows`` is the slice into the NLP vector; ``shape`` is (n_knots, dim) for knotted
    blocks and (1, dim) otherwise; ``knots`` the knot index of each row of ``shape``;
    ``scale`` the per-entry scale (physical = scale * stored).
    """

    name: str
    rows: slice
    shape: tuple[int, int]
    knots: list[int] | None = None
    scale: np.ndarray | None = None
    labels: list[str] | None = None
    #: for constraint blocks: what to try when this block is the hardest to meet
    hint: str | None = None

    @property
    def size(self) -> int:
        """Number of entries of the block in the NLP vector."""
        return self.rows.stop - self.rows.start

    def knot_entries(self) -> dict[int | None, np.ndarray]:
        """``knot -> indices into the NLP vector`` of every row of this block, in order
        (``None`` for a block without knots); a block may hold several rows per knot
        (e.g. one per segment between two knots)."""
        nk, dim = self.shape
        knots = self.knots if self.knots is not None else [None] * nk
        out: dict[int | None, list[np.ndarray]] = {}
        for j, k in enumerate(knots):
            start = self.rows.start + j * dim
            out.setdefault(k, []).append(np.arange(start, start + dim))
        return {k: np.concatenate(v) for k, v in out.items()}

    def locate(self, i: int) -> str:
        """Human name of entry ``i`` of this block, e.g. ``dynamics[23].slider``."""
        n_k, dim = self.shape
        k, j = divmod(i, dim)
        knot = self.knots[k] if self.knots is not None else None
        label = self.labels[j] if self.labels else (str(j) if dim > 1 else "")
        out = self.name + (f"[{knot}]" if knot is not None else "")
        return out + (f".{label}" if label else "")


class NLPBuilder:
    """Accumulates named blocks; :meth:`build` returns an :class:`NLP`."""

    def __init__(self, name: str = "nlp"):
        self.name = name
        self._x: list[ca.SX] = []
        self._lbx: list[np.ndarray] = []
        self._ubx: list[np.ndarray] = []
        self._x0: list[np.ndarray] = []
        self._p: list[ca.SX] = []
        self._p0: list[np.ndarray] = []
        self._g: list[ca.SX] = []
        self._lbg: list[np.ndarray] = []
        self._ubg: list[np.ndarray] = []
        self._costs: dict[str, ca.SX] = {}
        self.var_blocks: dict[str, Block] = {}
        self.par_blocks: dict[str, Block] = {}
        self.con_blocks: dict[str, Block] = {}
        self._nx = self._np = self._ng = 0
        self._pending: dict[str, list] = {}
        self._hints: dict[str, str] = {}
        self._fixed: list[tuple[str, str, int]] = []
        self._constant: list[tuple[str, ca.SX, np.ndarray, np.ndarray]] = []

    # -- variables ------------------------------------------------------------------
    def variable(
        self,
        name: str,
        dim: int,
        *,
        knots: list[int] | None = None,
        lb=-np.inf,
        ub=np.inf,
        init=0.0,
        scale=1.0,
        labels: list[str] | None = None,
    ) -> ca.SX:
        """Add a variable block; return its *physical* value, shape (dim, n_knots) or (dim, 1).

        ``lb``, ``ub``, ``init`` and ``scale`` are physical and broadcast to (n_knots, dim).
        """
        if name in self.var_blocks:
            raise ValueError(f"variable block {name!r} already exists")
        nk = len(knots) if knots is not None else 1
        scale = np.broadcast_to(np.asarray(scale, float), (nk, dim)).copy()
        sym = ca.SX.sym(name, dim, nk)
        flat = ca.vec(sym)  # column-major: knot-major over (dim, nk)
        n = dim * nk
        self.var_blocks[name] = Block(
            name, slice(self._nx, self._nx + n), (nk, dim), knots, scale.reshape(-1), labels
        )
        self._nx += n
        self._x.append(flat)
        for lst, val in ((self._lbx, lb), (self._ubx, ub), (self._x0, init)):
            arr = np.broadcast_to(np.asarray(val, float), (nk, dim)).reshape(-1) / scale.reshape(-1)
            lst.append(arr)
        return sym * ca.DM(scale.T)

    def parameter(self, name: str, dim: int = 1, *, value=None) -> ca.SX:
        """Add a parameter block (changed between solves without rebuilding).

        ``value`` is an optional default; a parameter without one must be given to every
        :meth:`NLP.params` call (so a value cannot go stale in a reused NLP)."""
        value = np.nan if value is None else value
        sym = ca.SX.sym(name, dim)
        self.par_blocks[name] = Block(name, slice(self._np, self._np + dim), (1, dim))
        self._np += dim
        self._p.append(sym)
        self._p0.append(np.broadcast_to(np.asarray(value, float), (dim,)).copy())
        return sym

    def fix(self, variable: str, knot_index: int, parameter: str) -> None:
        """Fix the entries of variable block ``variable`` at its ``knot_index``-th knot row to
        the (physical) value of parameter block ``parameter``: a *parameterized bound*
        ``lbx = ubx = p[parameter] / scale``, applied by :meth:`NLP.bounds` at every solve.

        The bounds stored in the NLP keep the parameter's default value, so a solver that
        reads ``nlp.lbx`` / ``nlp.ubx`` directly solves the default problem. Both blocks
        must exist and have the same dimension."""
        v, p = self.var_blocks[variable], self.par_blocks[parameter]
        if v.shape[1] != p.size:
            raise ValueError(
                f"parameter {parameter!r} has {p.size} entries, variable {variable!r} "
                f"{v.shape[1]} per knot"
            )
        self._fixed.append((parameter, variable, int(knot_index)))

    # -- constraints ----------------------------------------------------------------
    def constraint(
        self,
        name: str,
        expr,
        *,
        lb=0.0,
        ub=0.0,
        knot: int | None = None,
        scale=1.0,
        labels: list[str] | None = None,
        hint: str | None = None,
    ) -> None:
        """Add rows ``lb <= expr / scale <= ub`` (bounds given in scaled units) to block ``name``.

        Rows added under the same name with different ``knot`` values form one block;
        all additions to a block must have the same dimension. ``hint`` says, in plain
        language, what a user can change when this block is the hardest to meet (it is
        quoted by the failure diagnosis); the first hint given for a block is kept.
        """
        if hint is not None:
            self._hints.setdefault(name, hint)
        expr = ca.vec(ca.SX(expr))
        dim = expr.shape[0]
        if dim == 0:
            return
        scale = np.broadcast_to(np.asarray(scale, float), (dim,))
        rec = self._pending.setdefault(name, [])
        if rec and rec[0][0].shape[0] != dim:
            raise ValueError(
                f"constraint block {name!r}: rows of size {dim} added to a block of size "
                f"{rec[0][0].shape[0]}"
            )
        rec.append(
            (
                expr if np.all(scale == 1.0) else expr / ca.DM(scale),
                np.broadcast_to(np.asarray(lb, float), (dim,)),
                np.broadcast_to(np.asarray(ub, float), (dim,)),
                knot,
                labels,
            )
        )

    def cost(self, name: str, expr) -> None:
        """Add a named cost term (summed into the objective)."""
        self._costs[name] = self._costs.get(name, 0) + expr

    def take_constant_rows(self, knot: int) -> list[str]:
        """Take the rows added at ``knot`` that depend on no free variable (only on
        variables fixed by :meth:`fix` and on parameters) out of the NLP; return their
        block names, in order.

        A solver treats fixed variables as constants, so such a row is a constant: an
        all-zero row of the Jacobian (a singular KKT matrix when it is an equality), or an
        inequality whose slack is pinned to its bound (the knot-0 gap of a foot standing
        on the ground). The built NLP evaluates them on the fixed values instead
        (:meth:`NLP.constant_row_violations`). The rows of one :meth:`constraint` call are
        kept or taken together."""
        fixed = set()
        for _, variable, i in self._fixed:
            v = self.var_blocks[variable]
            start = v.rows.start + i * v.shape[1]
            fixed.update(range(start, start + v.shape[1]))
        x = ca.vertcat(*self._x)
        free = x[[j for j in range(self._nx) if j not in fixed]]
        names = []
        for name in list(self._pending):
            rows = self._pending[name]
            keep = []
            for r in rows:
                if r[3] == knot and not ca.depends_on(r[0], free):
                    self._constant.append((name, r[0], r[1], r[2]))
                    names.append(name)
                else:
                    keep.append(r)
            if keep:
                self._pending[name] = keep
            else:
                del self._pending[name]
        return list(dict.fromkeys(names))

    # -- output ---------------------------------------------------------------------
    def build(self) -> NLP:
        """Freeze the blocks into an :class:`NLP`."""
        for name, rows in self._pending.items():
            dim = rows[0][0].shape[0]
            knots = [r[3] for r in rows]
            n = dim * len(rows)
            self.con_blocks[name] = Block(
                name,
                slice(self._ng, self._ng + n),
                (len(rows), dim),
                knots if any(k is not None for k in knots) else None,
                None,
                rows[0][4],
                self._hints.get(name),
            )
            self._ng += n
            for expr, lb, ub, _, _ in rows:
                self._g.append(expr)
                self._lbg.append(lb)
                self._ubg.append(ub)
        self._pending = {}
        cat = lambda parts: np.concatenate(parts) if parts else np.zeros(0)
        fixed = []
        for parameter, variable, i in self._fixed:
            v = self.var_blocks[variable]
            start = v.rows.start + i * v.shape[1]
            fixed.append((parameter, slice(start, start + v.shape[1])))
        terms = dict(self._costs)
        f = sum(terms.values()) if terms else ca.SX(0)
        x, p = ca.vertcat(*self._x), ca.vertcat(*self._p)
        constant = None
        if self._constant:
            # the taken rows read only fixed entries: put x = p[parameter] / scale in
            idx = [j for _, rows in fixed for j in range(rows.start, rows.stop)]
            value = ca.vertcat(
                *[
                    p[self.par_blocks[parameter].rows] / ca.DM(_entry_scale(self.var_blocks, rows))
                    for parameter, rows in fixed
                ]
            )
            rows = ca.substitute(ca.vertcat(*[e for _, e, _, _ in self._constant]), x[idx], value)
            constant = (
                ca.Function("constant_rows", [p], [rows]),
                np.concatenate([lb for *_, lb, _ in self._constant]),
                np.concatenate([ub for *_, ub in self._constant]),
                [name for name, e, _, _ in self._constant for _ in range(e.shape[0])],
            )
        return NLP(
            name=self.name,
            x=x,
            p=p,
            f=f,
            g=ca.vertcat(*self._g),
            lbx=cat(self._lbx),
            ubx=cat(self._ubx),
            x0=cat(self._x0),
            p0=cat(self._p0),
            lbg=cat(self._lbg),
            ubg=cat(self._ubg),
            var_blocks=self.var_blocks,
            par_blocks=self.par_blocks,
            con_blocks=self.con_blocks,
            cost_terms=terms,
            fixed=fixed,
            constant_rows=constant,
        )


@dataclass
class NLP:
    """``min f(x, p)  s.t.  lbg <= g(x, p) <= ubg,  lbx <= x <= ubx`` with named blocks.

    ``x`` is stored scaled (see the module docstring); :meth:`unpack` returns physical
    values per variable block.
    """

    name: str
    x: ca.SX
    p: ca.SX
    f: ca.SX
    g: ca.SX
    lbx: np.ndarray
    ubx: np.ndarray
    x0: np.ndarray
    p0: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    var_blocks: dict[str, Block]
    par_blocks: dict[str, Block]
    con_blocks: dict[str, Block]
    cost_terms: dict[str, ca.SX] = field(default_factory=dict)
    build_time: float = 0.0
    #: parameterized bounds: (parameter block, variable rows) pairs (see NLPBuilder.fix)
    fixed: list[tuple[str, slice]] = field(default_factory=list)
    #: rows taken out as constants (NLPBuilder.take_constant_rows): ``(function of p, lb,
    #: ub, block of each row)``, or None
    constant_rows: tuple | None = None
    #: stage structure of a stage-wise NLP (None otherwise): per stage ``{x, u, link, path}``,
    #: the indices of its state and control entries, of its rows linking it to the next
    #: stage (``x_{k+1} - F(x_k, u_k) = 0``, in the order of ``x_{k+1}``) and of its own rows
    stages: list[dict] | None = None

    @property
    def nx(self) -> int:
        """Number of variables."""
        return self.x.shape[0]

    @property
    def ng(self) -> int:
        """Number of constraint rows."""
        return self.g.shape[0]

    def unpack(self, x) -> dict[str, np.ndarray]:
        """Physical values of every variable block, shape (n_knots, dim)."""
        x = np.asarray(x, float).reshape(-1)
        out = {}
        for name, b in self.var_blocks.items():
            out[name] = (x[b.rows] * b.scale).reshape(b.shape)
        return out

    def pack(self, values: dict[str, np.ndarray], base=None) -> np.ndarray:
        """Scaled NLP vector from physical block values; blocks not given keep ``base`` (or x0)."""
        x = np.array(self.x0 if base is None else base, float)
        for name, val in values.items():
            b = self.var_blocks[name]
            x[b.rows] = np.broadcast_to(np.asarray(val, float), b.shape).reshape(-1) / b.scale
        return x

    def params(self, values: dict[str, object] | None = None) -> np.ndarray:
        """Parameter vector: defaults, updated by ``values`` (block name -> value).

        Raises ``KeyError`` for an unknown name and ``ValueError`` when a parameter without
        a default is not given."""
        p = self.p0.copy()
        for name, val in (values or {}).items():
            if name not in self.par_blocks:
                raise KeyError(
                    f"unknown NLP parameter {name!r}; parameters: {', '.join(self.par_blocks)}"
                )
            p[self.par_blocks[name].rows] = val
        missing = [
            n
            for n, b in self.par_blocks.items()
            if np.any(np.isnan(p[b.rows]))
            and not np.any(np.isnan(np.asarray((values or {}).get(n, 0.0), float)))
        ]
        if missing:
            raise ValueError(f"NLP parameters without a value: {', '.join(missing)}")
        return p

    def constant_row_violations(self, p, tol: float) -> tuple[list[str], float]:
        """The blocks of the rows taken out as constants that parameter vector ``p`` (its
        fixed values) violates by more than ``tol`` (scaled units; NaN counts as
        violated), in order, and the largest violation."""
        if self.constant_rows is None:
            return [], 0.0
        fn, lb, ub, names = self.constant_rows
        r = np.array(fn(p)).reshape(-1)
        excess = np.maximum(np.maximum(lb - r, r - ub), 0.0)
        bad = np.flatnonzero(~(excess <= tol))
        if not bad.size:
            return [], 0.0
        return list(dict.fromkeys(names[i] for i in bad)), float(np.nanmax(excess))

    def bounds(self, p=None) -> tuple[np.ndarray, np.ndarray]:
        """``(lbx, ubx)`` of a solve with parameter vector ``p``: the stored bounds with every
        parameterized bound (:meth:`NLPBuilder.fix`) set from ``p`` (scaled units)."""
        if not self.fixed or p is None:
            return self.lbx, self.ubx
        p = np.asarray(p, float).reshape(-1)
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        for parameter, rows in self.fixed:
            value = p[self.par_blocks[parameter].rows]
            scale = self._scale(rows)
            lbx[rows] = ubx[rows] = value / scale
        return lbx, ubx

    def _scale(self, rows: slice) -> np.ndarray:
        """Per-entry scale of the variable entries ``rows`` (all within one block)."""
        return _entry_scale(self.var_blocks, rows)

    def signature(self) -> tuple:
        """Block layout: equal signatures mean iterates can be exchanged between the NLPs."""
        return (
            tuple((n, b.shape) for n, b in self.var_blocks.items()),
            tuple((n, b.shape) for n, b in self.con_blocks.items()),
        )

    def constraint_violation(self, g: np.ndarray) -> np.ndarray:
        """Per-row violation ``max(lbg - g, g - ubg, 0)`` in scaled units."""
        g = np.asarray(g, float).reshape(-1)
        return np.maximum(np.maximum(self.lbg - g, g - self.ubg), 0.0)

    def constraint_block(self, row: int) -> Block | None:
        """The constraint block holding row ``row`` (None when out of range)."""
        for b in self.con_blocks.values():
            if b.rows.start <= row < b.rows.stop:
                return b
        return None

    def locate_constraint(self, row: int) -> str:
        """Name of constraint row ``row``, e.g. ``dynamics[23].kfe``."""
        b = self.constraint_block(row)
        return b.locate(row - b.rows.start) if b is not None else f"g[{row}]"

    def locate_variable(self, i: int) -> str:
        """Name of variable entry ``i``, e.g. ``tau[12].kfe``."""
        for b in self.var_blocks.values():
            if b.rows.start <= i < b.rows.stop:
                return b.locate(i - b.rows.start)
        return f"x[{i}]"

    def describe(self) -> str:
        """A table of every block with its size (and the totals)."""
        lines = [
            f"NLP {self.name!r}: {self.nx} variables, {self.ng} constraints, "
            f"{self.p.shape[0]} parameters"
        ]
        for title, blocks in (
            ("variables", self.var_blocks),
            ("constraints", self.con_blocks),
            ("parameters", self.par_blocks),
        ):
            lines.append(f"  {title}:")
            for b in blocks.values():
                nk, dim = b.shape
                lines.append(f"    {b.name:<28} {b.size:>6}  ({nk} x {dim})")
        if self.cost_terms:
            lines.append("  cost terms: " + ", ".join(self.cost_terms))
        return "\n".join(lines)


def _entry_scale(var_blocks: dict[str, Block], rows: slice) -> np.ndarray:
    """Per-entry scale of the variable entries ``rows`` (all within one block)."""
    for b in var_blocks.values():
        if b.rows.start <= rows.start and rows.stop <= b.rows.stop:
            return b.scale[rows.start - b.rows.start : rows.stop - b.rows.start]
    raise ValueError(f"variable rows {rows} span more than one block")
