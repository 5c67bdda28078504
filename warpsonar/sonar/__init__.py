"""Sonar workflows on top of the solver: pings of a moving platform (:mod:`.pings`) and
sidescan images over many lines (:mod:`.sidescan`). The signal processing they use is
:mod:`warpsonar.processing` (pure functions)."""
