"""Shipped configs, found by name (``cimp plan hyl-jump``)."""
