"""Closed-loop, contact-implicit replanning in MuJoCo (``cimp mpc``) and its benchmark
(``cimp bench closed-loop``). See ``docs/mpc.md``."""
