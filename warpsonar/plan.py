"""``warpsonar plan``: what a run will cost, worked out before anything is allocated on the device.

For each tile: extent, node shape, spacing, order, points per wavelength at the scene's highest
frequency, Courant number, device bytes; the kernel variants the run compiles; what was left
out and why; total memory, cell updates per simulated second and in all; and an estimated run
time from a rate calibrated on this device with a small tile of the same kernels. By default
estimated from the tiles alone (nothing of the grid built); ``exact=True`` is the run's own
discretisation, its device arrays counted by the code that makes them (``plan_run``).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass, field

import numpy as np

from warpsonar.errors import SceneError
from warpsonar.grid.stencils import cfl_limit
from warpsonar.scene import SIDES
from warpsonar.grid.tiles import Tile

log = logging.getLogger("warpsonar")


@dataclass(frozen=True)
class TilePlan:
    """One tile of a plan.

    Attributes
    ----------
    tile : Tile
        The tile (an exact plan of a layout: with the band rows it carries).
    ppw : float
        Nodes per wavelength at the highest frequency and the slowest sound speed.
    courant : float
        r = c_max Δt / h as a fraction of the order's CFL limit.
    device_bytes, layer_bytes : int
        Its device memory, and of that its absorbing layers' (an estimated plan: upper bounds).
    sound_speed_array : bool
        Whether the update takes a sound-speed array (else a scalar, or the variable-density
        operator's materials).
    """

    tile: Tile
    ppw: float                    # nodes per wavelength at the highest frequency, slowest sound
    courant: float                # r = c_max Δt / h as a fraction of the order's CFL limit
    device_bytes: int
    layer_bytes: int
    sound_speed_array: bool


@dataclass(frozen=True)
class Plan:
    """What a run of a scene will do and cost (``plan_run``).

    Attributes
    ----------
    tiles : tuple of TilePlan
        Every array the run steps.
    dt, steps : float, int
        The time step (s) and the steps (an estimated plan: "about").
    dtype : str
        The precision.
    kernels, left_out : tuple of str
        The kernel variants the run compiles, and what it leaves out and why.
    device_bytes : int
        The device memory: the run's to the byte (``exact``), else an upper bound.
    cell_updates, cell_updates_per_simulated_second
        The work.
    calibrated_mcells_per_second, calibration
        The calibrated rate (None without calibration) and how it was measured.
    notes : tuple of str
        The interfaces, joined tiles, host memory and file size, and how the plan was made.
    exact : bool
        Whether the plan is the run's own discretisation (``plan_run(exact=True)``).
    choice : AutoChoice or None
        For an automatic layout, ``choose_layout``'s comparison of its tiles with the uniform
        tile of their predicted accuracy (the plan is of the one it runs).
    other_seconds : float or None
        The calibrated run-time estimate of the one it does not run (None: not calibrated).
    """

    tiles: tuple[TilePlan, ...]
    dt: float
    steps: int
    dtype: str
    kernels: tuple[str, ...]
    left_out: tuple[str, ...]
    device_bytes: int
    cell_updates: int
    cell_updates_per_simulated_second: float
    calibrated_mcells_per_second: float | None = None
    calibration: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)
    exact: bool = True            # False: estimated without building the grid (``plan_run``)
    choice: object = None
    other_seconds: float | None = None

    @property
    def estimated_seconds(self) -> float | None:
        r = self.calibrated_mcells_per_second
        return self.cell_updates / (r * 1e6) if r else None

    def format(self) -> str:
        """The plan as the text ``warpsonar plan`` prints."""
        out = []
        about = "" if self.exact else "at most "
        for k, tp in enumerate(self.tiles):
            t = tp.tile
            out.append(f"tile {k} ({t.name}): x = [{t.x[0]:.6g}, {t.x[1]:.6g}] m, z = [{t.z[0]:.6g}, {t.z[1]:.6g}] m, "
                       f"{t.nx + 1} x {t.nz + 1} nodes, dx = {t.dx:.4g} m, dz = {t.dz:.4g} m, order {t.order}"
                       + (f", time order {t.time_order}" if t.time_order != 2 else ""))
            out.append(f"  {tp.ppw:.1f} points per wavelength at the highest frequency; courant {tp.courant:.3f} of "
                       f"the CFL limit (r = {tp.courant * cfl_limit(t.order):.4f}); {about}"
                       f"{tp.device_bytes / 2**20:.2f} MiB on the device ({tp.layer_bytes / 2**20:.2f} MiB of "
                       f"absorbing layers)")
            if any(t.pml):
                out.append(f"  absorbing layers outside the domain (cells top, bottom, left, right): {t.pml}")
        if len(self.tiles) == 1:
            out.append("interfaces: none (one tile)")
        approx = "" if self.exact else "about "
        out.append(f"time: dt = {approx}{self.dt:.4g} s, {approx}{self.steps} steps, {self.dtype}")
        out.append("kernels compiled: " + ", ".join(self.kernels))
        for item in self.left_out:
            out.append(f"left out: {item}")
        out.append(f"memory: {about}{self.device_bytes / 2**20:.2f} MiB on the device")
        out.append(f"work: {self.cell_updates:.4g} cell updates, {self.cell_updates_per_simulated_second:.4g} per "
                   f"simulated second")
        if self.calibrated_mcells_per_second:
            out.append(f"estimated run time: {self.estimated_seconds:.3g} s at {self.calibrated_mcells_per_second:.0f} "
                       f"Mcells/s ({self.calibration})")
        if self.choice is not None:
            out += _choice_lines(self.choice, self.estimated_seconds, self.other_seconds)
        for note in self.notes:
            out.append(f"note: {note}")
        return "\n".join(out)


def _choice_lines(choice, seconds: float | None, other: float | None) -> list[str]:
    """The lines of a plan that compare an automatic layout's tiles with the uniform tile."""
    out = [choice.reason]
    if choice.uniform_cost is None:
        return out
    runs_tiles = choice.tiles_pay
    for name, p, runs in (("the tiles", choice.tiled_cost, runs_tiles),
                          ("the uniform tile", choice.uniform_cost, not runs_tiles)):
        errs = ", ".join(f"{100 * e:.2g} %" for e in p.tile_errors)
        est = seconds if runs else other
        when = f"; estimated run time {est:.3g} s" if est else ""
        out.append(f"  {name}{' (runs)' if runs else ''}: {p.describe()}, about {p.cells} cells x {p.steps} steps "
                   f"= {p.cell_updates:.4g} cell updates; predicted phase error {errs}{when}")
    return out


def _folds(order: int) -> str:
    """The folded pass, where the update takes it (stepper.FOLD_ORDERS)."""
    from warpsonar.solver.stepper import FOLD_ORDERS

    return "; folded where the buoyancy is constant" if order in FOLD_ORDERS else ""


def _update_kernel(order: int, dtype: str, kind: str, mechanisms: int | None = None) -> str:
    """The update a plan names: ``kind`` "uniform" or "field" (constant density), or "density"
    (the variable-density update; with ``mechanisms``, its relaxation mechanisms)."""
    if kind != "density":
        return f"update o{order} {dtype} {kind} (cell and row forms)"
    losses = "" if mechanisms is None else f", {mechanisms} relaxation mechanisms"
    return f"variable-density update o{order} {dtype}{losses} (cell and row forms{_folds(order)})"


def _correction_kernel(n: int, cells: int, m: int, dtype: str) -> str:
    return (f"time correction h{m} {dtype} (cell and row forms): the modified-equation leapfrog on {n} of "
            f"{cells} nodes (not on absorbing layers, a band's interpolated rows, density changes, rigid walls "
            f"or lossy media)")


def plan_run(scene, layout=None, device: str = "cpu", calibrate: bool = True, courant: float | None = None,
             threads: int | None = None, in_memory: bool = False, exact: bool = False) -> Plan:
    """What a run of ``scene`` will do and cost, worked out before it runs.

    Parameters
    ----------
    scene
        The physical description.
    layout
        As for ``Simulation``: None (the scene's ``[grid]`` on one tile), ``"auto"``, a
        ``TileLayout`` or resolved tiles. ``"auto"`` plans what ``choose_layout`` runs and
        compares it with the other (``Plan.choice``; calibrated, the other's estimate too).
    device
        The Warp device the run would take, and the calibration's.
    calibrate
        Time a small copy of the run's kernels (``threads`` CPU threads, as the run would take
        them) for a run-time estimate.
    courant
        Overrides ``scene.grid.courant``.
    in_memory
        The host memory of a run that keeps its records in memory (``run_scene``'s default);
        False: that of ``warpsonar run``, whose records stream to the file.
    exact
        False (default): nothing of the grid is built — the tiles, an estimated Δt and step
        count (each tile's constant-density CFL limit at the scene's fastest sound speed: exact
        for a constant-density tile, within a few per cent of the variable-density and coupled
        operators'), upper bounds of the device memory per tile and of the host memory and file
        (``warpsonar.coupling.resources``), the kernels the scene's features need and a
        layout's edges; milliseconds at any size. True: the run's own ``Simulation`` built with
        ``allocate=False`` — its discretisation (tiles with their band rows, Δt, steps, media,
        where each source and receiver lies) and the device state of every tile and interface,
        whose arrays are planned by the code that makes them in a run (so the device bytes are
        the run's); nothing is allocated on the device and no kernel is compiled, but the
        materials and the interface's maps are built on the host, as the run builds them.

    Returns
    -------
    Plan
        ``format()`` gives the text ``warpsonar plan`` prints.

    Raises
    ------
    SceneError
        A run the host cannot hold, a device that is not here, or a layout, option or point the
        discretisation cannot take (one sentence).
    """
    if isinstance(layout, str) and layout == "auto":
        from warpsonar.coupling.automatic import choose_layout

        choice = choose_layout(scene)
        plan = plan_run(scene, choice.layout, device, calibrate, courant, threads, in_memory, exact)
        other, seconds = choice.uniform if choice.tiles_pay else choice.tiled, None
        if calibrate and choice.uniform is not None:
            try:
                seconds = _estimated_plan(scene, other, device, True, courant, threads, in_memory).estimated_seconds
            except SceneError:              # a layout the scene's courant refuses: no estimate
                pass
        return dataclasses.replace(plan, choice=choice, other_seconds=seconds)
    if not exact:
        return _estimated_plan(scene, layout, device, calibrate, courant, threads, in_memory)
    from warpsonar.solver.simulation import Simulation

    sim = Simulation(scene, layout, device=device, courant=courant, threads=threads, in_memory=in_memory,
                     allocate=False)
    d = sim.discretisation
    joined = tuple(f"tiles {', '.join(repr(n) for n in names)} (one spacing and order, side by side) run as one "
                   f"array '{'+'.join(names)}'" for names in d.members if len(names) > 1)
    try:
        plan = (_plan_one(sim, device, calibrate, threads) if d.single
                else _plan_coupled(sim, device, calibrate, threads))
    finally:
        sim.close()
    r = d.resources
    sizes = () if r is None else (f"host memory at the run's peak at most {r.host_bytes / 2 ** 20:.4g} MiB "
                                  f"({r.snapshots} snapshots: {r.snapshot_bytes / 2 ** 20:.4g} MiB of them); "
                                  f"the file up to {r.file_bytes / 2 ** 20:.4g} MiB before compression",)
    return dataclasses.replace(plan, notes=joined + plan.notes + sizes)


def plan_scene(scene, device: str = "cpu", calibrate: bool = True, courant: float | None = None,
               exact: bool = False) -> Plan:
    """The ``Plan`` of a scene's run on its own ``[grid]`` (``plan_run`` without a layout)."""
    return plan_run(scene, None, device=device, calibrate=calibrate, courant=courant, exact=exact)


def plan_layout(scene, layout, device: str = "cpu", calibrate: bool = True, exact: bool = False) -> Plan:
    """The ``Plan`` of a scene on a tile layout (``warpsonar plan --tiles``): ``plan_run``."""
    return plan_run(scene, layout, device=device, calibrate=calibrate, exact=exact)


def _estimated_plan(scene, layout, device: str, calibrate: bool, courant, threads, in_memory: bool) -> Plan:
    """The plan of ``plan_run(exact=False)``: from the resolved tiles and the resource estimate,
    no array of the grid built."""
    from warpsonar.coupling.discretisation import checked_courant, layout_tiles, needs_density
    from warpsonar.coupling.resources import check_resources, estimate_resources
    from warpsonar.grid.media import MECHANISMS, is_lossy, scene_materials
    from warpsonar.grid.stencils import max_time_step
    from warpsonar.grid.tiles import join_side_by_side

    from warpsonar.solver import device as _device

    _device.resolve(device)                   # a device that is not here is refused as by the run
    tiles, members = join_side_by_side(layout_tiles(scene, layout))
    courant = checked_courant(tiles, scene.grid.courant if courant is None else float(courant))
    density = len(tiles) > 1 or needs_density(scene) or any(t.time_order == 4 for t in tiles)
    est = estimate_resources(scene, tiles, courant, density, in_memory=in_memory)
    check_resources(est, scene)
    g, c_max, f_max = scene.grid, float(scene.max_sound_speed()), scene.max_frequency()
    field = not density and not scene.water.sound_speed.is_uniform
    plans = tuple(TilePlan(tile=t, ppw=scene.min_sound_speed() / (f_max * max(t.dx, t.dz)),
                           courant=est.dt / max_time_step(t.order, t.spacing, c_max), device_bytes=dev,
                           layer_bytes=layer, sound_speed_array=field)
                  for t, dev, layer in zip(tiles, est.tile_device_bytes, est.tile_layer_bytes))
    lossy = is_lossy(scene)
    rigid = "rigid" in sum(scene_materials(scene), ())
    kernels, left_out = [], []
    kind = "density" if density else "field" if field else "uniform"
    mechanisms = (MECHANISMS if lossy else 0) if len(tiles) == 1 else None
    kernels += [_update_kernel(o, g.dtype, kind, mechanisms) for o in sorted({t.order for t in tiles})]
    kernels += [f"ghost fill h{m}" for m in sorted({t.halo for t in tiles})] + [f"sources and receivers {g.dtype}"]
    if any(any(t.pml) for t in tiles):
        kernels.append(f"absorbing layers ({', '.join(scene.boundary.sides('absorbing'))})")
    else:
        left_out.append("absorbing-layer kernels and memory: no side is absorbing")
    if density and rigid:
        kernels.append("rigid walls next to the rigid bodies")
    if any(t.time_order == 4 for t in tiles):
        kernels.append("time correction (the modified-equation leapfrog where the medium allows it)")
    if len(tiles) > 1:
        kernels.append("interface: band fill and scatter")
    elif not density and scene.seabed is not None:
        kernels.append("pressure-release seabed")
    if not density:
        left_out.append("variable-density operator: one density, no losses, no objects")
    joined = tuple(f"tiles {', '.join(repr(n) for n in names)} (one spacing and order, side by side) run as one "
                   f"array '{'+'.join(names)}'" for names in members if len(names) > 1)
    from warpsonar.coupling.layout import interfaces

    edges = tuple(f"interface: {e.a} ({e.side_a}) with {e.b} ({e.side_b}), x = [{e.start[0]:.6g}, {e.end[0]:.6g}] "
                  f"m, z = [{e.start[1]:.6g}, {e.end[1]:.6g}] m, " + (f"spacing ratio {e.ratio}" if e.ratio > 1 else
                  "one spacing (rows copied each way when one order, else a band)")
                  for e in interfaces(tiles))
    cells = sum(t.cells for t in tiles)
    rate, how, notes = None, "", ()
    if calibrate:
        try:
            if len(tiles) == 1:
                rate, how = _calibrate(scene, tiles[0], est.dt, device, threads=threads)
            else:
                stack = all(t.x[0] <= scene.domain.x[0] and t.x[1] >= scene.domain.x[1] for t in tiles)
                rate, how = _calibrate_layout(scene, tiles, est.dt, device, cells, whole=not stack, threads=threads)
        except SceneError as exc:
            notes = (f"no run-time estimate: the miniature could not be built ({exc})",)
    notes = joined + edges + notes + (
        f"estimated without building the grid: Δt from each tile's constant-density CFL limit at c = {c_max:g} "
        f"m/s, memory as upper bounds; plan --exact builds the run's own discretisation and counts its arrays "
        f"to the byte (as much host memory as the run's set-up)",
        f"host memory at the run's peak at most {est.host_bytes / 2 ** 20:.4g} MiB ({est.snapshots} snapshots: "
        f"{est.snapshot_bytes / 2 ** 20:.4g} MiB of them); the file up to {est.file_bytes / 2 ** 20:.4g} MiB "
        f"before compression")
    return Plan(tiles=plans, dt=est.dt, steps=est.steps, dtype=g.dtype, kernels=tuple(kernels),
                left_out=tuple(left_out), device_bytes=est.device_bytes, cell_updates=cells * est.steps,
                cell_updates_per_simulated_second=cells / est.dt, calibrated_mcells_per_second=rate,
                calibration=how, notes=notes, exact=False)


def _walls(stepper) -> int:
    """Nodes whose divergence reads a narrowed face next to a rigid body (0: none)."""
    walls = getattr(stepper, "_walls", None)
    return 0 if walls is None else len(walls["nodes"])


def _corrected(stepper) -> int:
    """Nodes of a tile's time correction (0: none)."""
    corr = getattr(stepper, "_corr", None)
    return 0 if corr is None else int(corr.nodes)


def _plan_one(sim, device: str, calibrate: bool, threads: int | None = None) -> Plan:
    """A one-tile simulation's plan (``sim`` built with ``allocate=False``)."""
    d, st = sim.discretisation, sim.steppers[0]
    scene, part = d.scene, d.parts[0]
    tile, medium, g = part.tile, part.medium, scene.grid
    field = medium is None and not np.isscalar(part.sound_speed)
    m = tile.halo
    pml_sides = [s for s, n in zip(SIDES, tile.pml) if n]
    layer_bytes = st.pml_bytes
    seabed = st._seabed is not None
    nbytes = st.device_bytes()
    f_max = scene.max_frequency()
    ppw = scene.min_sound_speed() / (f_max * max(tile.dx, tile.dz))
    kind = "field" if field else "uniform"
    left_out = []
    if medium is not None:
        L = medium.mechanisms
        kernels = [_update_kernel(tile.order, g.dtype, "density", L), f"ghost fill h{m}",
                   f"sources and receivers {g.dtype}"]
        if not L:
            left_out.append("relaxation memories: no material has attenuation > 0")
        if medium.x_reach is not None:
            kernels.append(f"rigid walls: {_walls(st)} nodes next to narrowed stencils")
        else:
            left_out.append("rigid-wall corrections: no rigid body")
        n_corr = _corrected(st)
        if n_corr:
            kernels.append(_correction_kernel(n_corr, tile.cells, m, g.dtype))
    else:
        kernels = [_update_kernel(tile.order, g.dtype, kind), f"ghost fill h{m}", f"sources and receivers {g.dtype}"]
        left_out.append("variable-density operator: one density, no losses, no objects")
        if not field:
            left_out.append("sound-speed array: the water's sound speed is uniform (a scalar in the kernel)")
    if pml_sides:
        kernels.append(f"absorbing layers o{tile.order} {g.dtype} {kind} ({', '.join(pml_sides)})")
    else:
        left_out.append("absorbing-layer kernels and memory: no side is absorbing")
    if seabed:
        kernels.append(f"pressure-release seabed h{m}")
    elif medium is None:
        left_out.append("seabed mask: no [seabed]")
    left_out.append("interface buffers: one tile")
    rate, how = None, ""
    if calibrate:
        rate, how = _calibrate(scene, tile, d.dt, device, threads=threads)
    return Plan(tiles=(TilePlan(tile=tile, ppw=ppw, courant=d.courant, device_bytes=nbytes, layer_bytes=layer_bytes,
                                sound_speed_array=field),),
                dt=d.dt, steps=d.steps, dtype=g.dtype, kernels=tuple(kernels), left_out=tuple(left_out),
                device_bytes=nbytes, cell_updates=tile.cells * d.steps,
                cell_updates_per_simulated_second=tile.cells / d.dt, calibrated_mcells_per_second=rate,
                calibration=how)


def _calibrate(scene, tile: Tile, dt: float, device: str, nodes: int = 384, steps: int = 60,
               threads: int | None = None) -> tuple[float, str]:
    """Mcells/s of the same kernels (order, precision, sound-speed kind, absorbing sides) on a
    tile of at most ``nodes``² domain nodes at the scene's spacing."""
    from warpsonar.scene import Domain, OutputSpec, PointSource, Receiver, Scene, TimeSpec
    from warpsonar.solver.simulation import Simulation

    nx = min(nodes, tile.nx + 1 - tile.layers("left") - tile.layers("right"))
    nz = min(nodes, tile.nz + 1 - tile.layers("top") - tile.layers("bottom"))
    x0, z0 = scene.domain.x[0], scene.domain.z[0]
    dom = Domain(x=(x0, x0 + (nx - 1) * tile.dx), z=(z0, z0 + (nz - 1) * tile.dz))
    centre = (0.5 * (dom.x[0] + dom.x[1]), 0.5 * (dom.z[0] + dom.z[1]))
    small = Scene(domain=dom, water=scene.water, boundary=scene.boundary,
                  sources=(PointSource(centre, scene.sources[0].signal, "calibration"),),
                  receivers=(Receiver(centre, "calibration"),),
                  grid=dataclasses.replace(scene.grid, ppw=None, dx=max(tile.dx, tile.dz), order=tile.order,
                                           time_order=tile.time_order),
                  time=TimeSpec((steps + 20) * dt), output=OutputSpec())
    sim = Simulation(small, device=device, threads=threads)
    try:
        st = sim.stepper
        st.advance(10)
        t0 = time.perf_counter()
        st.advance(steps)
        sec = time.perf_counter() - t0
        cells = sim.tile.cells
        shape = f"{sim.tile.nx + 1} x {sim.tile.nz + 1}"
    finally:
        sim.close()
    return cells * steps / sec / 1e6, f"calibrated on {device} with {steps} steps of a {shape}-node tile"


def _plan_coupled(sim, device: str, calibrate: bool, threads: int | None = None) -> Plan:
    """A simulation of several coupled tiles (built with ``allocate=False``): every tile (band
    rows included), every interface, the device bytes of every tile and of the interface maps."""
    d = sim.discretisation
    scene, cp, g = d.scene, d.coupling, d.scene.grid
    tplans, total, corrections = [], 0, []
    f_max = scene.max_frequency()
    for part, st in zip(d.parts, sim.steppers):
        t = part.tile
        nbytes = st.device_bytes()
        n_corr = _corrected(st)
        if n_corr:
            corrections.append(f"tile '{t.name}': " + _correction_kernel(n_corr, t.cells, t.halo, g.dtype))
        total += nbytes
        ppw = scene.min_sound_speed() / (f_max * max(t.dx, t.dz))
        tplans.append(TilePlan(tile=t, ppw=ppw, courant=d.dt / part.limit, device_bytes=nbytes,
                               layer_bytes=st.pml_bytes, sound_speed_array=True))
    cpu = sim.device.is_cpu
    separable = cpu and cp.separable                      # the interface's CPU form (kernels/exchange.py)
    maps = sim._coupled.interface_bytes
    total += maps
    cells = d.cells
    edges = tuple(_edge_note(cp, e) for e in cp.edges) + tuple(_patch_note(cp, p) for p in cp.patches)
    kernels = tuple(_update_kernel(o, g.dtype, "density") for o in sorted({t.order for t in cp.tiles}))
    kernels += ("interface: band fill and scatter (separable row loops)" if separable else
                "interface: band fill and scatter (separable row loops along top and bottom edges; gathers, one "
                "loop each, for vertical edges and corners)" if cpu else
                "interface: band fill and scatter (gathers, one thread per node)",)
    kernels += tuple(corrections)
    left_out = ("the constant-density update: every tile of a tiled layout uses the flux form",)
    notes = (f"interface maps: {maps / 2 ** 20:.2f} MiB",) + tuple(f"interface: {e}" for e in edges)
    rate, how = None, ""
    if calibrate:
        try:
            rate, how = _calibrate_layout(scene, d.tiles, d.dt, device, cells, whole=not cp.separable,
                                          threads=threads)
        except SceneError as exc:          # a scene whose miniature cannot be built: say so, plan on
            notes += (f"no run-time estimate: the layout's miniature could not be built ({exc})",)
    return Plan(tiles=tuple(tplans), dt=d.dt, steps=d.steps, dtype=g.dtype, kernels=kernels, left_out=left_out,
                device_bytes=total, cell_updates=cells * d.steps, cell_updates_per_simulated_second=cells / d.dt,
                calibrated_mcells_per_second=rate, calibration=how, notes=notes)


def _edge_note(cp, e) -> str:
    """One edge of a coupling as the plan names it: a copy edge's rows, or a blended edge's band
    and the cells each of its tiles needs across it (stack.edge_cells)."""
    from warpsonar.coupling.stack import edge_cells

    up, lo, c, f = (cp.tiles[k] for k in (e.upper, e.lower, e.coarse, e.fine))
    if e.copy:
        return (f"{up.name} over {lo.name} (the same h = {up.dx:.4g} m and order {up.order}): a copy of "
                f"{e.ghost_rows} rows each way")
    need_c, need_f = edge_cells(e.ratio, c.order, f.order)
    return (f"{c.name} (h = {c.dx:.4g} m, order {c.order}) over {f.name} (ratio {e.ratio}, order {f.order}): a band "
            f"of {len(e.closure.band)} fine rows; it needs at least {need_c} cells of the coarse tile and {need_f} of "
            f"the fine one across the edge")


def _patch_note(cp, p) -> str:
    """A fine rectangle of a patch layout as the plan names it: its coupled sides and corners."""
    from warpsonar.coupling.patches import corners

    c, f = cp.tiles[0], p.tile
    sides = ", ".join(p.coupled)
    cs = corners(p)
    corner = f"; corners {', '.join(cs)} (the tensor band)" if cs else ""
    plural = "s" if len(p.coupled) > 1 else ""
    return (f"fine tile {p.own.name} (h = {f.dx:.4g} m, order {f.order}) in {c.name} (h = {c.dx:.4g} m, order "
            f"{c.order}, ratio {int(round(c.dx / f.dx))}): coupled on its {sides} side{plural}{corner}, a band of "
            f"{max(p.ext.values())} fine cells")


def _calibrate_layout(scene, tiles, dt: float, device: str, cells: int, columns: int = 96,
                      steps: int = 200, whole: bool = False, threads: int | None = None) -> tuple[float, str]:
    """Mcells/s of a *miniature* of the layout on this device: the same tiles (orders, spacings,
    depths, absorbing layers), edges and interface, ``columns`` cells of the coarsest tile wide,
    run by a ``Simulation`` with the workers the full run would take
    (a stack's work per step grows with its width; a one-tile calibration would leave out the
    interface's fills and scatters). ``whole``: the layout itself, 50 steps (fine patches in a
    coarse array: a narrower copy would cut the patches)."""
    from warpsonar.scene import Domain, OutputSpec, PointSource, Receiver, TimeSpec
    from warpsonar.solver.simulation import Simulation
    from warpsonar.solver.stepper import default_threads

    x0, x1 = scene.domain.x
    coarse = max(t.dx for t in tiles)
    width = min(columns, int(round((x1 - x0) / coarse))) * coarse
    if whole:
        width, steps = x1 - x0, 50
    cols = lambda t: t.layers("left") + round(width / t.dx) + t.layers("right")
    mini = tiles if whole else tuple(dataclasses.replace(t, extent=((t.x[0], t.x[0] + cols(t) * t.dx), t.z),
                                                         divisions=(cols(t), t.nz))
                                     for t in tiles)
    z0, z1 = scene.domain.z
    centre = (x0 + 0.5 * width, 0.5 * (z0 + z1))
    small = dataclasses.replace(scene, domain=Domain((x0, x0 + width), (z0, z1)), objects=(),
                                sources=(PointSource(centre, scene.sources[0].signal, "calibration"),),
                                receivers=(Receiver(centre, "calibration"),),
                                time=TimeSpec((steps + 20) * dt), output=OutputSpec())
    sim = Simulation(small, mini, device=device, time_step=dt, check_interval=0,
                     threads=threads or default_threads(cells))
    try:
        sim.advance(10)
        t0 = time.perf_counter()
        sim.advance(steps)
        sec = time.perf_counter() - t0
        n = sim.cells
    finally:
        sim.close()
    return n * steps / sec / 1e6, (f"calibrated on {device} with {steps} steps of the layout {width:.4g} m wide, "
                                   f"{n} cells, {sim.workers} worker{'s' if sim.workers > 1 else ''}")
