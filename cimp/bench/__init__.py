"""Benchmarks shipped with cimp (``cimp bench ...``); scripts in ``benchmarks/`` call the same code."""
