"""Built-in tasks (the ``cimp.tasks`` entry-point group): ``jump`` (:mod:`cimp.tasks.jump`)."""
