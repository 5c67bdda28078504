"""Studies of the solver against exact answers: exact solutions (``exact``), error against run
time of tile layouts (``accuracy``), the stability suite (``stability``), absorbing-layer
reflection (``absorbing``) and Collins' RAM as a reference model (``ram``, needs the optional
``pyram``)."""
