"""Built-in recipes (the ``cimp.recipes`` entry-point group): ``single``, ``hierarchical``
and ``discovery`` (:mod:`cimp.recipes.builtin`)."""
