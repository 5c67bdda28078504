"""Studies of the solver against exact answers: exact solutions (``exact``), error against run
time of tile layouts (``accuracy``), the stability suite (``stability``) and absorbing-layer
reflection (``absorbing``)."""
