"""Device state and the time loop (Warp): every device array made and counted in one place
(``memory``), a tile's arrays and prepared launches (``stepper``), several coupled tiles
(``coupled``), the CPU worker pool (``workers``), the one ``Simulation`` for any layout
(``simulation``), where its records go as it runs (``records``), the discrete energy
(``energy``), device names (``device``) and the progress bar (``progress``)."""
