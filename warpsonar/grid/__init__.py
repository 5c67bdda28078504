"""One tile's discretisation, on the host (numpy): the tile (:mod:`.tiles`), finite-difference
coefficients, CFL limits and dispersion (:mod:`.stencils`), materials on the grid with the
exact-interface averaging (:mod:`.media`), off-grid points (:mod:`.points`), absorbing-layer
profiles (:mod:`.absorbing`) and where the fourth-order time correction runs
(:mod:`.correction`). No Warp import."""
