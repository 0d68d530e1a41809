"""Benchmarks shipped with cimp (``cimp bench ...``).

Scripts in ``benchmarks/`` call the same code.
"""
