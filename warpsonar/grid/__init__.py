"""One tile's discretisation, on the host (numpy, no Warp): the tile (``tiles``), its sides and
their ghost-node rule (``sides``), finite-difference coefficients, CFL limits and dispersion
(``stencils``), materials on the grid with the exact-interface averaging (``media``), off-grid
points (``points``), absorbing-layer profiles (``absorbing``) and where the fourth-order time
correction runs (``correction``)."""
