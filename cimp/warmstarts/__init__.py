"""Built-in warm starts (the ``cimp.warmstarts`` entry-point group): ``standing``,
``resample``, ``centroidal_to_full`` and ``same_structure`` (:mod:`cimp.warmstarts.builtin`);
``lift`` lives with the kinematic baselines (:mod:`cimp.baseline.lift`)."""
