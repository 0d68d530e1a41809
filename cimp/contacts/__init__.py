"""Terrains, the complementarity contact model and its relaxations."""
