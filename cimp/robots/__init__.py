"""Robots shipped with cimp. More robots register as plugins in the ``cimp.robots`` group."""
