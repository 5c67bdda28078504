"""A scene on a tile layout, discretised on the host: tiles, coupling, media, Δt, placement.

``discretise`` turns (scene, layout) into a ``Discretisation``: everything a run
decides before it allocates device memory, computed once and shared by the
``Simulation`` that runs it. One tile is a layout with no edges:

- **one tile** (the scene's ``[grid]``, or a layout that resolves to a single array): the
  constant-density update where the scene allows it (a scalar or per-node sound speed, the
  seabed's pressure-release rows: an exact odd mirror for a flat seabed), the variable-density
  (flux) operator otherwise (warpsonar/grid/media.py); Δt = ``courant`` × the CFL limit of that
  operator, ``courant`` < 1;
- **several tiles** (tiles of one spacing and order side by side first joined into one array):
  the energy-conserving coupling of warpsonar/coupling/interface.py (a stack) or warpsonar/coupling/patches.py
  (fine rectangles in coarse water), every tile on the flux operator with the coupling's weights
  folded into its coefficients; Δt = ``courant`` × the smallest of the tiles' own limits,
  ``courant`` ≤ ``COUPLING_MARGIN``.

The reported ``courant`` is always Δt over the limit it was measured against, whether Δt came
from ``courant`` or from ``time_step``.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.points import PointStencil, point_stencil
from warpsonar.grid.stencils import cfl_limit, max_time_step
from warpsonar.grid.tiles import Tile, join_side_by_side, single_tile
from warpsonar.coupling.resources import step_count
from warpsonar.scene import SIDES

log = logging.getLogger("warpsonar")


def needs_density(scene) -> bool:
    """Whether the scene needs the variable-density operator (a fluid or rigid seabed, losses,
    or any object: objects of every material are laid on the grid by warpsonar/grid/media.py);
    otherwise the cheaper constant-density update runs."""
    return bool(scene.has_variable_density() or scene.objects)


def node_sound_speed(scene, tile: Tile):
    """The sound speed at the tile's nodes: a scalar for a uniform scene (no array), else an
    array of the tile's node shape (absorbing layers included)."""
    ssp = scene.water.sound_speed
    return float(ssp.bounds()[1]) if ssp.is_uniform else ssp.sample(tile.x_nodes(), tile.z_nodes())


def layer_profiles(scene, tile: Tile, dt: float, c_max: float, at: str = "nodes") -> dict:
    """CPML profiles of a tile's absorbing sides (none: an empty dict, nothing allocated), at
    the layer nodes or (variable density) at the faces between them, from the scene's
    ``[boundary.absorbing]`` (α at half the top frequency unless given)."""
    from warpsonar.grid.absorbing import layer_profile

    spec = scene.boundary.absorbing
    f_alpha = spec.alpha_frequency if spec.alpha_frequency is not None else 0.5 * scene.max_frequency()
    out = {}
    for side, cells in zip(SIDES, tile.pml):
        if cells:
            h = tile.dz if side in ("top", "bottom") else tile.dx
            out[side] = layer_profile(cells, h, dt, c_max, spec.reflection, spec.kappa_max, spec.power,
                                      2 * math.pi * f_alpha, outward=1 if side in ("bottom", "right") else -1, at=at)
    return out


def time_stepping(scene, tile: Tile, courant: float, medium=None):
    """(c at the nodes, c_max, Δt, steps) of one tile: Δt = courant × the CFL limit of the
    tile's order for its spacings and the fastest node, and the fewest steps that cover the
    duration. With a ``medium`` (variable density) the limit is that of its operator
    (``max_time_step``) and c at the nodes is None."""
    if medium is not None:
        c_nodes, c_max = None, float(scene.max_sound_speed())
        dt = courant * medium.max_time_step(tile.order, tile.spacing)
    else:
        c_nodes = node_sound_speed(scene, tile)
        c_max = float(np.max(c_nodes))
        dt = courant * max_time_step(tile.order, tile.spacing, c_max)
    return c_nodes, c_max, dt, step_count(scene.time.duration, dt)


@dataclass(frozen=True)
class TilePart:
    """One array of a discretisation.

    Attributes
    ----------
    tile
        Its tile.
    sides
        The side kinds its ghost nodes mirror ("interface" where a neighbour fills them).
    medium
        Its medium (None: the constant-density update with ``sound_speed`` at the nodes).
    sound_speed
        The sound speed at the nodes, for the constant-density update.
    sources
        The sources it holds: (scene index, stencil) pairs.
    receivers
        The receivers it holds: (scene index, stencil) pairs.
    layers
        Its absorbing layers' profiles at nodes.
    face_layers
        Its absorbing layers' profiles at faces.
    limit
        Its own stable Δt (s): the run's Δt is ``courant`` times the smallest.
    seabed_rows
        A pressure-release seabed's first row per column (constant density only).
    rows
        The rows that hold unknowns (several tiles only).
    correction
        The time correction's region (several tiles only).
    """

    tile: Tile
    sides: object
    medium: object
    sound_speed: object
    sources: tuple[tuple[int, PointStencil], ...]
    receivers: tuple[tuple[int, PointStencil], ...]
    layers: dict
    face_layers: dict | None
    limit: float
    seabed_rows: np.ndarray | None = None
    rows: tuple[int, int] | None = None
    correction: object = None


@dataclass(frozen=True)
class Discretisation:
    """A scene on its arrays (``discretise``).

    Attributes
    ----------
    scene
        The ``Scene``.
    parts
        One ``TilePart`` per array.
    members
        The layout's tile names of each array.
    coupling
        The coupling between the arrays (None for one tile).
    dt
        Δt (s).
    steps
        The step count.
    courant
        The courant number Δt / ``limit``.
    limit
        The smallest stable Δt of the parts (s).
    c_max
        The fastest sound speed (m/s).
    resources
        The run's size as estimated before any array was built (a
        ``warpsonar.coupling.resources.ResourceEstimate``).
    """

    scene: object
    parts: tuple[TilePart, ...]
    members: tuple[tuple[str, ...], ...]
    coupling: object
    dt: float
    steps: int
    courant: float
    limit: float
    c_max: float
    resources: object = None

    @property
    def tiles(self) -> tuple[Tile, ...]:
        return tuple(p.tile for p in self.parts)

    @property
    def single(self) -> bool:
        """One array, no interface."""
        return self.coupling is None

    @property
    def cells(self) -> int:
        return sum(t.cells for t in self.tiles)

    @property
    def n_samples(self) -> int:
        return self.steps + 1

    def source_signals(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """s(tₙ) of the scene's sources at the steps n of [start, stop) (default: the whole run).

        Returns
        -------
        numpy.ndarray
            Shape [n_sources, stop − start].
        """
        sc = self.scene
        stop = self.n_samples if stop is None else stop
        t = self.dt * np.arange(start, stop)
        return np.array([s.signal(t) for s in sc.sources]).reshape(len(sc.sources), t.size)

    def source_abs_sums(self, block: int) -> np.ndarray:
        """Σₙ |s(tₙ)| of each source over the whole run, evaluated ``block`` steps at a time."""
        out = np.zeros(len(self.scene.sources))
        for a in range(0, self.n_samples, block):
            out += np.abs(self.source_signals(a, min(a + block, self.n_samples))).sum(axis=1)
        return out


def layout_tiles(scene, layout=None, tile: Tile | None = None) -> tuple[Tile, ...]:
    """The resolved tiles of ``layout``: None (the scene's ``[grid]`` as one tile, or ``tile``),
    ``"auto"`` (``choose_layout``: the tiles of ``auto_layout``, or the uniform tile of their
    predicted accuracy where that is cheaper), a ``TileLayout``, a ``Tile`` or resolved tiles."""
    from warpsonar.coupling.automatic import choose_layout
    from warpsonar.coupling.layout import TileLayout, resolve_layout

    if layout is not None and tile is not None:
        raise SceneError("give a layout or a tile, not both")
    if layout is None:
        return (tile or single_tile(scene),)
    if isinstance(layout, str):
        if layout != "auto":
            raise SceneError(f"layout = '{layout}' is not a layout: give 'auto', a TileLayout or tiles")
        choice = choose_layout(scene)
        log.info("%s", choice.reason)
        layout = choice.layout
    if isinstance(layout, TileLayout):
        return tuple(resolve_layout(layout, scene))
    if isinstance(layout, Tile):
        return (layout,)
    return tuple(layout)


def _checked_time_step(time_step: float, limit: float, allow_unstable: bool, what: str) -> float:
    if not 0 < time_step <= limit * (1 + 1e-12) and not allow_unstable:
        raise SceneError(f"time_step = {time_step:.6g} s must be positive and at most {limit:.6g} s, {what}")
    return float(time_step)


def discretise(scene, layout=None, *, tile: Tile | None = None, courant: float | None = None,
               allow_unstable: bool = False, averaging: str | None = None, time_step: float | None = None,
               variable_density: bool | None = None, in_memory: bool = True) -> Discretisation:
    """``scene`` on ``layout``, on the host.

    Parameters
    ----------
    scene
        A ``Scene``.
    layout
        As for ``layout_tiles``: None (the scene's ``[grid]`` as one tile, or ``tile``),
        ``"auto"`` (``choose_layout``), a ``TileLayout``, a ``Tile`` or resolved tiles.
    tile
        The one tile to run on, without a layout.
    courant, allow_unstable, averaging, time_step, variable_density
        As for ``Simulation``.
    in_memory
        Whether the run's records are held in memory, for its size estimate.

    Raises
    ------
    SceneError
        Of one sentence for a layout, an option or a point the discretisation cannot take.
    """
    from warpsonar.coupling.resources import check_resources, estimate_resources

    tiles, members = join_side_by_side(layout_tiles(scene, layout, tile))
    courant = scene.grid.courant if courant is None else float(courant)
    averaging = averaging or scene.grid.averaging
    est = None
    if courant > 0 and (time_step is None or time_step > 0):      # before any array is built
        density = (len(tiles) > 1 or bool(variable_density) or needs_density(scene)
                   or any(t.time_order == 4 for t in tiles))
        est = estimate_resources(scene, tiles, courant, density, time_step, in_memory=in_memory)
        check_resources(est, scene)
    if len(tiles) == 1:
        d = _one_tile(scene, tiles[0], members, courant, allow_unstable, averaging, time_step, variable_density)
    else:
        d = _coupled(scene, tiles, members, courant, allow_unstable, averaging, time_step, variable_density)
    return dataclasses.replace(d, resources=est)


def checked_courant(tiles, courant: float, allow_unstable: bool = False) -> float:
    """``courant`` if a run on ``tiles`` may take it (one tile: in (0, 1); several: in (0,
    ``COUPLING_MARGIN``]; any positive value with ``allow_unstable``), else a SceneError."""
    if len(tiles) > 1:
        from warpsonar.coupling.tiled import tiled_courant

        return tiled_courant(courant, allow_unstable)
    if not 0 < courant < (math.inf if allow_unstable else 1):
        raise SceneError(f"courant = {courant} must be in (0, 1): the leapfrog scheme of order "
                         f"{tiles[0].order} is unstable above r = c·Δt/h = {cfl_limit(tiles[0].order):.4f}")
    return courant


def _one_tile(scene, t, members, courant, allow_unstable, averaging, time_step, variable_density):
    checked_courant((t,), courant, allow_unstable)
    if variable_density is False and needs_density(scene):
        raise SceneError("variable_density = False, but the scene needs the variable-density operator "
                         "(a fluid or rigid seabed, objects or losses)")
    if variable_density is False and t.time_order == 4:
        raise SceneError("variable_density = False, but grid.time_order = 4 runs its correction with the "
                         "variable-density operator: give time_order = 2 or leave variable_density out")
    medium = None
    if variable_density or needs_density(scene) or t.time_order == 4:
        from warpsonar.grid.media import medium_grid

        medium = medium_grid(scene, t, averaging=averaging)
    c_nodes, c_max, dt, steps = time_stepping(scene, t, courant, medium)
    limit = (medium.max_time_step(t.order, t.spacing) if medium is not None
             else max_time_step(t.order, t.spacing, c_max))
    if time_step is not None:
        dt = _checked_time_step(time_step, limit, allow_unstable, f"the stable limit of this tile (order {t.order})")
        steps = step_count(scene.time.duration, dt)
    b, kind = scene.boundary, scene.grid.interpolation
    sources = tuple((i, point_stencil(t, b, s.position, kind, f"source '{s.name}'", source=True))
                    for i, s in enumerate(scene.sources))
    receivers = tuple((i, point_stencil(t, b, r.position, kind, f"receiver '{r.name}'"))
                      for i, r in enumerate(scene.receivers))
    seabed_rows = None
    if medium is None and getattr(scene, "seabed", None) is not None:
        zb = scene.seabed.shape.depth(t.x_nodes())
        seabed_rows = np.clip(np.ceil((zb - t.z[0]) / t.dz - 1e-9), 0, t.nz + 1).astype(np.int32)
    part = TilePart(tile=t, sides=b, medium=medium, sound_speed=c_nodes, sources=sources, receivers=receivers,
                    layers=layer_profiles(scene, t, dt, c_max),
                    face_layers=layer_profiles(scene, t, dt, c_max, "faces") if medium is not None else None,
                    limit=limit, seabed_rows=seabed_rows)
    return Discretisation(scene=scene, parts=(part,), members=members, coupling=None, dt=dt, steps=steps,
                          courant=dt / limit, limit=limit, c_max=c_max)


def _coupled(scene, tiles, members, courant, allow_unstable, averaging, time_step, variable_density):
    from warpsonar.coupling.tiled import (COUPLING_MARGIN, correction_regions, couple, physical_media, place,
                                          tile_sides, weighted_media)

    if variable_density is False:
        raise SceneError("variable_density = False, but a layout of several tiles runs the variable-density "
                         "operator on every tile: leave variable_density out")
    cp = couple(scene, tiles)
    checked_courant(tiles, courant, allow_unstable)
    physical = physical_media(scene, cp, averaging)
    media, limits = weighted_media(scene, cp, physical)
    limit = min(limits)
    dt = courant * limit
    if time_step is not None:
        dt = _checked_time_step(time_step, COUPLING_MARGIN * limit, allow_unstable,
                                f"{COUPLING_MARGIN:g} of this layout's stable limit")
    steps = step_count(scene.time.duration, dt)
    c_max = float(scene.max_sound_speed())
    n = len(cp.tiles)
    sides = tile_sides(scene.boundary, n, cp)
    placed = {"sources": [[] for _ in range(n)], "receivers": [[] for _ in range(n)]}
    for key, items in (("sources", scene.sources), ("receivers", scene.receivers)):
        for i, item in enumerate(items):
            k, st = place(cp, sides, item.position, scene.grid.interpolation, f"'{item.name}'",
                          source=key == "sources")
            placed[key][k].append((i, st))
    regions = correction_regions(scene, cp, sides, physical)
    parts = []
    for k, (t, m) in enumerate(zip(cp.tiles, media)):
        parts.append(TilePart(tile=t, sides=sides[k], medium=m, sound_speed=None,
                              sources=tuple(placed["sources"][k]), receivers=tuple(placed["receivers"][k]),
                              layers=layer_profiles(scene, t, dt, c_max),
                              face_layers=layer_profiles(scene, t, dt, c_max, "faces"), limit=limits[k],
                              rows=cp.update_rows[k], correction=regions[k]))
    return Discretisation(scene=scene, parts=tuple(parts), members=members, coupling=cp, dt=dt, steps=steps,
                          courant=dt / limit, limit=limit, c_max=c_max)
