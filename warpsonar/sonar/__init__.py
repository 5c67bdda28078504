"""Sonar workflows on top of the solver: pings of a moving platform (``pings``), sidescan images
over many lines (``sidescan``) and where the lines run, in this process or on Dask
(``schedulers``). The signal processing they use is ``warpsonar.processing`` (pure functions)."""
