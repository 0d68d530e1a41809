"""What cimp does with a finished plan: the independent physics check
(:mod:`cimp.analysis.check`), the discovered contact sequence (:mod:`cimp.analysis.sequence`)
and the figure (:mod:`cimp.analysis.plotting`). Above ``cimp.core``: core imports none of it.
(Sampling a plan in continuous time is the plan's own meaning: :mod:`cimp.core.interpolate`.)"""
