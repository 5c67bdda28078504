"""Several tiles, on the host (numpy, no Warp): tile-layout files and the automatic layout
(``layout``), the 1-D design of an edge between tiles of different spacing and order
(``interface``), a stack's maps and the maps every coupling hands the solver (``stack``), fine
rectangles in coarse water (``patches``), the weighted media, Δt and placement of a coupled
layout (``tiled``), composite snapshots (``mosaic``), and the discretisation of a scene on any
layout (``discretisation``), which a simulation, ``plan`` and ``sidescan`` share."""
