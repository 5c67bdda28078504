"""Device state and the time loop (Warp): a tile's arrays and prepared launches
(:mod:`.stepper`), several coupled tiles (:mod:`.coupled`), the CPU worker pool
(:mod:`.workers`), the one :class:`~warpsonar.solver.simulation.Simulation` for any layout
(:mod:`.simulation`), the discrete energy (:mod:`.energy`), device names (:mod:`.device`) and
the progress bar (:mod:`.progress`)."""
