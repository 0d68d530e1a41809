"""Move a primal-dual iterate between NLPs of one transcription with different horizons.

A shrinking-horizon replan at knot ``s`` of a plan solves the same task over the
remaining ``N - s`` intervals: its knot ``j`` is the old plan's knot ``j + s``. Every
block of a cimp NLP is named and knows the knot of each of its rows
(:class:`~cimp.core.nlp.Block`), so the map is exact and generic: row ``j`` of block ``B``
of the new NLP takes row ``j + s`` of block ``B`` of the old one (variables, their bound
multipliers and the constraint multipliers alike). Rows without a counterpart (a block the
old NLP does not have, or a knot it does not cover) keep the new NLP's initial guess and a
zero multiplier; blocks without knots are copied when their shapes agree.

By Bellman's principle a task whose cost is a sum over knots (the jump's) has this tail
as its optimum when the new initial state is the old plan's state at knot ``s``.
"""

from __future__ import annotations

import numpy as np


def _pairs(src_blocks, dst_blocks, shift: int):
    """``(src indices, dst indices, src block, dst block)`` of every row with a counterpart."""
    for name, b in dst_blocks.items():
        a = src_blocks.get(name)
        if a is None or a.shape[1] != b.shape[1]:
            continue
        src, dst = a.knot_entries(), b.knot_entries()
        knotted = a.knots is not None and b.knots is not None
        if not knotted and a.shape != b.shape:
            continue
        i_src, i_dst = [], []
        for k, rows in dst.items():
            key = k + shift if knotted else k
            if key in src and src[key].size == rows.size:
                i_src.append(src[key])
                i_dst.append(rows)
        if i_dst:
            yield np.concatenate(i_src), np.concatenate(i_dst), a, b


def _cat(parts, dtype=int) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros(0, dtype)


def _maps(src, dst, shift: int):
    """The index maps of :func:`shift_iterate` from ``src`` to ``dst`` at ``shift``: variable
    indices and the factor between their scales, constraint indices. Computed once per
    (source, shift) and kept on ``dst`` (a closed loop shifts between the same few NLPs at
    every period; the structure of an NLP does not change once built)."""
    cache = dst.__dict__.setdefault("_shift_maps", {})
    hit = cache.get((id(src), shift))
    if hit is not None and hit[0] is src:  # the reference keeps ``id(src)`` unique
        return hit[1]
    xs, xd, fx = [], [], []
    for i_src, i_dst, a, b in _pairs(src.var_blocks, dst.var_blocks, shift):
        xs.append(i_src)
        xd.append(i_dst)
        fx.append(a.scale[i_src - a.rows.start] / b.scale[i_dst - b.rows.start])
    gs, gd = [], []
    for i_src, i_dst, _, _ in _pairs(src.con_blocks, dst.con_blocks, shift):
        gs.append(i_src)
        gd.append(i_dst)
    maps = (_cat(xs), _cat(xd), _cat(fx, float), _cat(gs), _cat(gd))
    cache[(id(src), shift)] = (src, maps)
    return maps


def shift_iterate(src, x, lam_x, lam_g, dst, shift: int):
    """The iterate ``(x, lam_x, lam_g)`` of NLP ``src`` (scaled units) moved onto NLP
    ``dst``, whose knot ``j`` is ``src``'s knot ``j + shift``; returns the new
    ``(x, lam_x, lam_g)`` (see the module docstring)."""
    if shift < 0:
        raise ValueError(f"shift must be >= 0 knots (got {shift})")
    x, lam_x, lam_g = (np.asarray(a, float).reshape(-1) for a in (x, lam_x, lam_g))
    nx, ng = dst.nx, dst.ng
    if x.shape != (src.nx,) or lam_x.shape != (src.nx,) or lam_g.shape != (src.ng,):
        raise ValueError(
            f"iterate sizes x {x.shape}, lam_x {lam_x.shape}, lam_g {lam_g.shape} do not match "
            f"the source NLP ({src.nx} variables, {src.ng} constraints)"
        )
    x_new, lx_new, lg_new = np.array(dst.x0, float), np.zeros(nx), np.zeros(ng)
    xs, xd, factor, gs, gd = _maps(src, dst, shift)
    x_new[xd] = x[xs] * factor  # physical values agree
    lx_new[xd] = lam_x[xs] / factor
    lg_new[gd] = lam_g[gs]
    return x_new, lx_new, lg_new
