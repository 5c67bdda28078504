"""Several tiles, on the host (numpy): tile-layout files and the automatic layout
(:mod:`.layout`), the energy-conserving interface between tiles of different spacing and order
(:mod:`.interface`: the 1-D design and the stack maps), fine rectangles in coarse water
(:mod:`.patches`), the weighted media, Δt and placement of a coupled layout (:mod:`.tiled`),
composite snapshots (:mod:`.mosaic`), and the discretisation of a scene on any layout
(:mod:`.discretisation`), which a simulation, ``plan`` and ``sidescan`` share. No Warp import."""
