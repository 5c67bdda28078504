"""``warpsonar plan``: the plan's memory, time step and steps are those of the run itself."""

import pytest

from conftest import scene_text
from warpsonar.coupling.automatic import auto_layout
from warpsonar.plan import plan_scene
from warpsonar.scene import parse_scene
from warpsonar.solver.simulation import Simulation

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 4 }'
SEABED = '\n[seabed]\nkind = "pressure-release"\ndepth = 0.08\nfractal = { dimension = 1.5, rms = 0.003, outer_scale = 0.05 }\n'


FLUID = ('\n[seabed]\ndepth = 0.08\nsound_speed = 1700.0\ndensity = 1900.0\nattenuation = 0.5\n'
         '\n[[object]]\nshape = "circle"\ncentre = [0.05, 0.07]\nradius = 0.006\nmaterial = "rigid"\n')


@pytest.mark.parametrize("variant", ["plain", "layers", "profile-float64", "seabed", "fluid-seabed"])
def test_plan_counts_what_the_run_allocates(variant):
    kw = dict(sources=[(0.05, 0.03, TONE)], receivers=[(0.06, 0.04), (0.031, 0.0513)], grid="ppw = 12",
              duration=4e-5)
    if variant == "layers":
        kw.update(bottom="absorbing", left="absorbing", right="absorbing")
    if variant == "profile-float64":
        kw.update(dtype="float64", left="absorbing")
    text = scene_text(**kw)
    if variant == "profile-float64":
        text = text.replace("sound_speed = 1500.0", "sound_speed = { z = [0.0, 0.1], c = [1500.0, 1540.0] }")
    if variant == "seabed":
        text += SEABED
    if variant == "fluid-seabed":
        text = scene_text(**dict(kw, bottom="absorbing", left="absorbing")) + FLUID
    scene = parse_scene(text)
    plan = plan_scene(scene, calibrate=False, exact=True)
    sim = Simulation(scene)
    try:
        assert plan.device_bytes == sim.stepper.device_bytes()
        assert plan.tiles[0].layer_bytes == sim.stepper.pml_bytes
        assert plan.dt == sim.dt and plan.steps == sim.steps
        assert plan.cell_updates == sim.tile.cells * sim.steps
    finally:
        sim.close()
    left = " ".join(plan.left_out)
    assert ("no side is absorbing" in left) == (variant in ("plain", "seabed"))
    if variant == "fluid-seabed":
        assert sim.medium.mechanisms == 3 and sim.medium.x_reach is not None
        assert any("variable-density update" in k for k in plan.kernels)
        assert any("rigid walls" in k for k in plan.kernels)
        return
    assert ("uniform" in left) == (variant != "profile-float64")
    assert ("no [seabed]" in left) == (variant != "seabed")
    assert "variable-density operator" in left


def _warp_arrays(obj, seen=None, found=None):
    """Every Warp array reachable from ``obj`` through attributes and containers, once each."""
    import types

    import warp as wp

    seen = set() if seen is None else seen
    found = {} if found is None else found
    if id(obj) in seen:
        return found
    seen.add(id(obj))
    if isinstance(obj, wp.array):
        found[obj.ptr] = obj.capacity
    elif isinstance(obj, dict):
        for v in obj.values():
            _warp_arrays(v, seen, found)
    elif isinstance(obj, (list, tuple, set)):
        for v in obj:
            _warp_arrays(v, seen, found)
    elif hasattr(obj, "__dict__") and (type(obj).__module__.startswith("warpsonar.solver")
                                       or isinstance(obj, types.SimpleNamespace)):
        for k, v in vars(obj).items():
            if k not in ("tile", "medium", "_region", "device", "_mem", "_pool", "programs", "interior", "steppers"):
                _warp_arrays(v, seen, found)
    return found


@pytest.mark.parametrize("variant", ["layers", "fluid-seabed", "time-order-4"])
def test_the_counted_bytes_are_the_arrays_the_run_holds(variant):
    """Independently of the count: every Warp array a tile's state holds (found by walking its
    attributes) adds up to the bytes its DeviceMemory counted, one tile and several."""
    kw = dict(sources=[(0.05, 0.03, TONE)], receivers=[(0.06, 0.04)], grid="ppw = 12", duration=4e-5,
              bottom="absorbing", left="absorbing")
    text = scene_text(**kw) + (FLUID if variant != "layers" else "")
    if variant == "time-order-4":
        text = text.replace("ppw = 12", "ppw = 12\ntime_order = 4")
    scene = parse_scene(text)
    tiled = auto_layout(scene)                      # its tiles (choose_layout would run one tile here)
    for layout in (None, tiled) if variant == "fluid-seabed" else (None,):
        sim = Simulation(scene, layout, threads=2)
        try:
            for st in sim.steppers:
                assert sum(_warp_arrays(st).values()) == st.device_bytes() > 0
            assert (sim._coupled is not None) == (layout is tiled)
            if sim._coupled is not None:
                maps = _warp_arrays([sim._coupled._maps, sim._coupled._buffers])
                assert sum(maps.values()) == sim._coupled.interface_bytes > 0
        finally:
            sim.close()


def test_plan_calibrates_an_estimate_and_formats():
    scene = parse_scene(scene_text(sources=[(0.05, 0.03, TONE)], grid="ppw = 12", duration=4e-5))
    plan = plan_scene(scene)
    assert plan.calibrated_mcells_per_second > 0
    assert plan.estimated_seconds == pytest.approx(plan.cell_updates / plan.calibrated_mcells_per_second / 1e6)
    text = plan.format()
    for needle in ("nodes", "points per wavelength", "courant", "MiB", "kernels compiled", "left out",
                   "estimated run time"):
        assert needle in text


def test_plan_of_a_tile_layout_counts_what_the_tiled_run_allocates():
    from warpsonar.coupling.layout import parse_layout
    from warpsonar.plan import plan_layout
    from warpsonar.solver.simulation import Simulation

    text = scene_text(x=(0.0, 0.048), z=(0.0, 0.096), top="pressure-release", bottom="absorbing", left="absorbing",
                      right="absorbing", sources=[(0.024, 0.02, TONE)], receivers=[(0.03, 0.03), (0.02, 0.08)],
                      grid="dx = 1e-3", duration=2e-5)
    scene = parse_scene(text + "\n[seabed]\ndepth = 0.085\nsound_speed = 1700.0\ndensity = 1900.0\nattenuation = 0.5\n")
    layout = parse_layout("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.06]\ndx = 3e-3\norder = 8\n"
                          "[[tile]]\nx = [0.0, 0.048]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n")
    plan = plan_layout(scene, layout, calibrate=False, exact=True)
    ts = Simulation(scene, layout)
    try:
        assert plan.device_bytes == ts.device_bytes()
        assert plan.dt == ts.dt and plan.steps == ts.steps
        assert [t.tile for t in plan.tiles] == list(ts.tiles)
    finally:
        ts.close()
    text = plan.format()
    assert "interface:" in text and "band of" in text and "tile 1" in text
    assert "it needs at least 17 cells of the coarse tile and 10 of the fine one across the edge" in text
    timed = plan_layout(scene, layout)                   # calibrated on a miniature of the layout itself
    assert timed.calibrated_mcells_per_second > 0 and "of the layout" in timed.calibration
    assert timed.estimated_seconds == pytest.approx(timed.cell_updates / timed.calibrated_mcells_per_second / 1e6)
    assert "estimated run time" in timed.format()
    same = parse_layout("[[tile]]\nx = [0.0, 0.048]\nz = [0.0, 0.05]\ndx = 1e-3\norder = 4\n"
                        "[[tile]]\nx = [0.0, 0.048]\nz = [0.05, 0.096]\ndx = 1e-3\norder = 4\n")
    copied = plan_layout(scene, same, calibrate=False, exact=True)
    assert "a copy of 3 rows each way" in copied.format()
    ts = Simulation(scene, same)
    try:
        assert copied.device_bytes == ts.device_bytes() and copied.steps == ts.steps
    finally:
        ts.close()
    # a T-junction of one kind: the fine tiles side by side run as one array, and the plan says so
    tee = parse_layout("[[tile]]\nname = 'water'\nx = [0.0, 0.048]\nz = [0.0, 0.06]\ndx = 3e-3\norder = 8\n"
                       "[[tile]]\nname = 'west'\nx = [0.0, 0.021]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n"
                       "[[tile]]\nname = 'east'\nx = [0.021, 0.048]\nz = [0.06, 0.096]\ndx = 1e-3\norder = 4\n")
    joined = plan_layout(scene, tee, calibrate=False, exact=True)
    assert joined.device_bytes == plan.device_bytes and joined.steps == plan.steps
    assert "tiles 'west', 'east' (one spacing and order, side by side) run as one array 'west+east'" in joined.format()
    assert [t.tile.name for t in joined.tiles] == ["water", "west+east"]


def test_plan_of_a_patch_layout_counts_what_the_run_allocates():
    """A fine patch on the absorbing bottom, coupled on three sides: the plan's bytes, Δt and tiles
    are the run's, and it names the patch's coupled sides and corners."""
    from warpsonar.coupling.layout import parse_layout
    from warpsonar.plan import plan_layout
    from warpsonar.solver.simulation import Simulation

    text = scene_text(x=(0.0, 0.108), z=(0.0, 0.108), top="pressure-release", bottom="absorbing", left="absorbing",
                      right="absorbing", sources=[(0.054, 0.02, TONE)], receivers=[(0.03, 0.03), (0.054, 0.09)],
                      grid="dx = 1e-3", duration=2e-5)
    scene = parse_scene(text)
    t = lambda n, x, z, dx, o: f"[[tile]]\nname = '{n}'\nx = {list(x)}\nz = {list(z)}\ndx = {dx}\norder = {o}\n"
    layout = parse_layout(t("water", (0.0, 0.108), (0.0, 0.054), 3e-3, 4)
                          + t("west", (0.0, 0.039), (0.054, 0.108), 3e-3, 4)
                          + t("patch", (0.039, 0.069), (0.054, 0.108), 1e-3, 4)
                          + t("east", (0.069, 0.108), (0.054, 0.108), 3e-3, 4))
    plan = plan_layout(scene, layout, calibrate=False, exact=True)
    ts = Simulation(scene, layout)
    try:
        assert plan.device_bytes == ts.device_bytes()
        assert plan.dt == ts.dt and plan.steps == ts.steps
        assert [p.tile for p in plan.tiles] == list(ts.tiles)
    finally:
        ts.close()
    out = plan.format()
    assert ("fine tile patch (h = 0.001 m, order 4) in water+west+east (h = 0.003 m, order 4, ratio 3): coupled on "
            "its top, left, right sides; corners top-left, top-right (the tensor band)") in out
    assert "separable row loops along top and bottom edges; gathers, one loop each, for vertical edges" in out


@pytest.mark.parametrize("layout", [None, "stack", "patch"])
def test_plan_of_time_order_4_counts_the_correction_as_the_run(layout):
    """[grid] time_order = 4: the plan names the correction's nodes and counts its three arrays
    as the run allocates them, on one tile (a rigid cylinder, a lossy fluid seabed, absorbing
    sides), a stack and a patch layout."""
    from warpsonar.coupling.layout import parse_layout
    from warpsonar.plan import plan_layout
    from warpsonar.solver.simulation import Simulation

    text = scene_text(x=(0.0, 0.108), z=(0.0, 0.108), top="pressure-release", bottom="absorbing", left="absorbing",
                      right="rigid", sources=[(0.054, 0.02, TONE)], receivers=[(0.03, 0.03), (0.054, 0.09)],
                      grid="dx = 1e-3", duration=2e-5).replace("[grid]", "[grid]\ntime_order = 4")
    t = lambda n, x, z, dx, o: f"[[tile]]\nname = '{n}'\nx = {list(x)}\nz = {list(z)}\ndx = {dx}\norder = {o}\n"
    if layout is None:
        scene = parse_scene(text + FLUID.replace("0.08", "0.095"))
        plan, sim = plan_scene(scene, calibrate=False, exact=True), Simulation(scene)
        steppers = [sim.stepper]
    else:
        scene = parse_scene(text)
        lay = parse_layout(t("water", (0.0, 0.108), (0.0, 0.054), 3e-3, 8) + t("band", (0.0, 0.108), (0.054, 0.108),
                                                                               1e-3, 4)
                           if layout == "stack" else
                           t("water", (0.0, 0.108), (0.0, 0.054), 3e-3, 4)
                           + t("west", (0.0, 0.039), (0.054, 0.108), 3e-3, 4)
                           + t("patch", (0.039, 0.069), (0.054, 0.108), 1e-3, 4)
                           + t("east", (0.069, 0.108), (0.054, 0.108), 3e-3, 4))
        plan, sim = plan_layout(scene, lay, calibrate=False, exact=True), Simulation(scene, lay)
        steppers = sim.steppers
    try:
        assert plan.device_bytes == (sim.stepper.device_bytes() if layout is None else sim.device_bytes())
        nodes = [st._corr.nodes for st in steppers if st._corr is not None]
        assert nodes and all(n > 0 for n in nodes)
        named = " ".join(k for k in plan.kernels if "time correction" in k)
        assert all(f"on {n} of" in named for n in nodes)
        assert "time order 4" in plan.format()
    finally:
        sim.close()


def test_plan_previews_run_quick_and_threads(capsys):
    """``plan --quick`` plans what ``run --quick`` runs (half the resolution), and ``--threads``
    is the calibration's."""
    from warpsonar import cli
    from warpsonar.plan import plan_run
    from warpsonar.runner import builtin_scene, quick_scene

    assert cli.main(["plan", "--quick", "--no-calibrate"]) == 0
    quick = capsys.readouterr().out
    full = plan_run(builtin_scene(), calibrate=False)
    half = plan_run(quick_scene(builtin_scene()), calibrate=False)
    assert half.cell_updates < full.cell_updates / 4
    assert f"{half.tiles[0].tile.nx + 1} x {half.tiles[0].tile.nz + 1} nodes" in quick
    assert cli.main(["plan", "--threads", "1"]) == 0
    assert "estimated run time" in capsys.readouterr().out
    assert cli.main(["plan", "--threads", "0"]) == 2


def test_the_default_plan_builds_nothing_of_the_grid(monkeypatch):
    """Without --exact: no material, interface or device array is built (the builders raise),
    a scene of 2.9·10⁷ nodes plans in a few MB of Python memory, and its figures bound
    the run's: device bytes above the exact count, Δt the run's for a constant-density tile and
    within 6 % of it otherwise (4–5 % here: the variable-density and coupled limits are below the
    staggered CFL limit at the fastest sound speed)."""
    import tracemalloc

    from warpsonar.coupling import tiled
    from warpsonar.coupling.layout import parse_layout
    from warpsonar.grid import media
    from warpsonar.plan import plan_layout

    fluid = scene_text(sources=[(0.05, 0.03, TONE)], receivers=[(0.06, 0.04)], grid="ppw = 12", duration=4e-5,
                       bottom="absorbing", left="absorbing") + FLUID
    plain = scene_text(sources=[(0.05, 0.03, TONE)], receivers=[(0.06, 0.04)], grid="ppw = 12", duration=4e-5,
                       bottom="absorbing")
    layout = parse_layout("[[tile]]\nx = [0.0, 0.1]\nz = [0.0, 0.05]\ndx = 2e-3\norder = 8\n"
                          "[[tile]]\nx = [0.0, 0.1]\nz = [0.05, 0.1]\ndx = 1e-3\norder = 4\n")
    exact = {name: (plan_scene(parse_scene(t), calibrate=False, exact=True),
                    plan_layout(parse_scene(t), layout, calibrate=False, exact=True))
             for name, t in (("fluid", fluid), ("plain", plain))}

    def refused(*a, **k):
        raise AssertionError("the default plan built the grid")

    monkeypatch.setattr(media, "medium_grid", refused)
    monkeypatch.setattr(tiled, "couple", refused)
    for name, t in (("fluid", fluid), ("plain", plain)):
        one, two = plan_scene(parse_scene(t), calibrate=False), plan_layout(parse_scene(t), layout, calibrate=False)
        for est, ex in zip((one, two), exact[name]):
            assert not est.exact and ex.exact and "plan --exact" in est.format()
            assert est.device_bytes >= ex.device_bytes
            assert [a.tile.name for a in est.tiles] == [b.tile.name for b in ex.tiles]
            assert est.kernels[0].split(" (")[0] == ex.kernels[0].split(" (")[0]
            assert abs(est.dt / ex.dt - 1) < 0.06
        assert "interface: tile0 (bottom) with tile1 (top)" in two.format() and "spacing ratio 2" in two.format()
        # one tile: the same tile, and each figure bounds the run's own
        assert one.tiles[0].tile == exact[name][0].tiles[0].tile
        assert one.tiles[0].device_bytes >= exact[name][0].tiles[0].device_bytes
        assert one.tiles[0].layer_bytes >= exact[name][0].tiles[0].layer_bytes
        if name == "plain":
            assert one.dt == exact[name][0].dt and one.steps == exact[name][0].steps
    big = parse_scene(plain.replace("ppw = 12", "dx = 2e-5"))          # a run of about 0.6 GB
    tracemalloc.start()
    plan = plan_scene(big, calibrate=False)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert plan.tiles[0].tile.cells > 2.5e7 and peak < 16 * 2 ** 20


def test_plan_of_the_automatic_layout_compares_the_tiles_with_the_uniform_tile():
    """plan_run(scene, "auto") plans what the run would take and, calibrated, estimates the
    other candidate's run time too; both lines follow the sentence the run prints."""
    from warpsonar.plan import plan_run

    scene = parse_scene(scene_text(sources=[(0.05, 0.03, TONE)], receivers=[(0.06, 0.04)], grid="ppw = 12",
                                   duration=4e-5, bottom="absorbing", left="absorbing") + FLUID)
    plan = plan_run(scene, "auto")
    ch = plan.choice
    assert ch is not None and not ch.tiles_pay and [t.tile.name for t in plan.tiles] == ["uniform"]
    assert plan.estimated_seconds > 0 and plan.other_seconds > 0
    text = plan.format()
    assert ch.reason in text.splitlines()
    assert text.count("; estimated run time ") == 2 and "  the uniform tile (runs): " in text
    assert plan_run(scene, auto_layout(scene), calibrate=False).choice is None      # a layout given: no comparison
