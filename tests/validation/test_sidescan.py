"""Sidescan lines over a flat seabed with one object: the echo is in the right lines and range
cells; Dask and serial runs give the same file bit for bit; an interrupted run resumes to it.

The scene (a 0.4 m x 0.22 m across-track plane, 8 points per wavelength at the 40 kHz Ricker's
upper -6 dB edge, about 14 000 nodes and 780 steps per line): a source 5 cm below an absorbing
surface with a receiver 1 cm under it, a flat pressure-release seabed 0.15 m below the
source, and a rigid cylinder of radius 2 cm, 4 cm above the seabed and 0.21 m across-track,
present only in the lines whose position y_k = k x 1 cm lies in its along-track extent
[0.02, 0.045] m: lines 2, 3 and 4 of 8. The intensity is the matched-filter envelope
(replica: the injected signal), whose peak falls at an echo's delay.

Expected echo: the specular point P of the cylinder for the (slightly bistatic) pair minimises
|P - S| + |P - R|; its echo arrives at (|P - S| + |P - R|) / c (the monostatic 2 d / c with d the
mean of the two distances). A range cell is the pulse's resolution c / (2B), B its -6 dB
bandwidth: one cell is 1/B of two-way time. The first highlight after the seabed echo, the
first local maximum of the intensity within 6 dB of the largest beyond the seabed echo, must
lie within one cell of that time (later highlights are the seabed-object multipaths: the echo
via one and two bounces off the pressure-release seabed, as strong as the direct one, 45 and
about 100 us later). Lines without the cylinder must have nothing within 20 dB of it there.
"""

import math
import time

import h5py
import numpy as np
import pytest

from warpsonar.scene import parse_scene
from warpsonar.sonar.sidescan import VOLATILE_ATTRS, read_sidescan, sidescan

C = 1500.0
SOURCE, RECEIVER = np.array([0.05, 0.05]), np.array([0.05, 0.06])
CENTRE, RADIUS, SEABED = np.array([0.26, 0.14]), 0.02, 0.2
EXTENT = (0.02, 0.045)
LINES, SPACING = 8, 0.01

SCENE = f"""
[domain]
x = [0.0, 0.4]
z = [0.0, 0.22]

[water]
sound_speed = {C}

[boundary]
top = "absorbing"
bottom = "rigid"
left = "absorbing"
right = "absorbing"

[seabed]
kind = "pressure-release"
depth = {SEABED}

[[object]]
name = "cylinder"
shape = "circle"
centre = [{CENTRE[0]}, {CENTRE[1]}]
radius = {RADIUS}
material = "rigid"

[[source]]
name = "tx"
position = [{SOURCE[0]}, {SOURCE[1]}]
signal = {{ type = "ricker", frequency = 40e3 }}

[[receiver]]
name = "rx"
position = [{RECEIVER[0]}, {RECEIVER[1]}]

[grid]
ppw = 8
order = 4

[time]
duration = 4.5e-4
"""

OPTIONS = dict(lines=LINES, line_spacing=SPACING, object_extent={"cylinder": EXTENT}, matched_filter=True)
SKIP = set(VOLATILE_ATTRS) | {"DIMENSION_LIST", "REFERENCE_LIST"}


def contents(path) -> dict:
    """Every dataset and every attribute (but the volatile ones and HDF5's own references)."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[f"dataset {name}"] = obj[...]
            for k, v in obj.attrs.items():
                if k not in SKIP:
                    out[f"attribute {name}@{k}"] = v
        visit("/", f)
        f.visititems(visit)
    return out


def assert_same_file(a, b):
    ca, cb = contents(a), contents(b)
    assert sorted(ca) == sorted(cb)
    differ = [k for k in ca if not np.array_equal(np.asarray(ca[k]), np.asarray(cb[k]),
                                                  equal_nan=np.asarray(ca[k]).dtype.kind == "f")]
    assert not differ, f"differ: {differ[:10]}"


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    d = tmp_path_factory.mktemp("sidescan")
    t0 = time.perf_counter()
    r = sidescan(parse_scene(SCENE), output=d / "serial.h5", png=d / "serial.png", scheduler="serial", **OPTIONS)
    return d, r, time.perf_counter() - t0


def expected_delay() -> float:
    a = np.linspace(0, 2 * np.pi, 200001)
    p = CENTRE[None, :] + RADIUS * np.stack([np.cos(a), np.sin(a)], axis=1)
    return float(np.min(np.hypot(*(p - SOURCE).T) + np.hypot(*(p - RECEIVER).T)) / C)


def bandwidth(signal, dt) -> float:
    """The -6 dB bandwidth (Hz) of an injected signal."""
    spec = np.abs(np.fft.rfft(signal, 1 << 16))
    f = np.fft.rfftfreq(1 << 16, dt)
    band = f[spec >= 0.5 * spec.max()]
    return float(band.max() - band.min())


def test_object_echo_in_the_expected_lines_and_range_cells(serial):
    d, r, wall = serial
    assert r.complete and r.line_complete.all() and r.lines_run == tuple(range(LINES))
    sf = read_sidescan(d / "serial.h5")
    np.testing.assert_array_equal(sf.intensity, r.intensity)
    t, inten = sf.time, sf.intensity
    dt = t[1] - t[0]
    src = sf.line(0).source_signal[0]
    cell = 1.0 / bandwidth(src, dt)                          # two-way time of one range cell c / (2B)
    t_obj = expected_delay()
    t_seabed = ((SEABED - SOURCE[1]) + (SEABED - RECEIVER[1])) / C
    present = [k for k in range(LINES) if EXTENT[0] <= k * SPACING <= EXTENT[1]]
    assert present == [2, 3, 4]
    ref = np.nanmax(inten)
    seabed_peak = inten[:, np.abs(t - t_seabed) < cell].max(axis=1)
    # beyond the seabed echo: once the intensity has fallen 30 dB below the seabed echo's peak
    after = [np.argmax((t > t_seabed) & (inten[k] < 10 ** (-30 / 20) * seabed_peak[k])) for k in range(LINES)]
    near = np.abs(t - t_obj) <= cell
    errors = {}
    for k in present:
        row = inten[k, after[k]:]
        top = row.max()
        peaks = [i for i in range(1, row.size - 1) if row[i] >= row[i - 1] and row[i] >= row[i + 1]
                 and row[i] >= 0.5 * top]
        t_hi = t[after[k] + peaks[0]]
        errors[k] = t_hi - t_obj
        assert abs(t_hi - t_obj) <= cell, (k, t_hi, t_obj, cell)
        assert 20 * math.log10(top / ref) > -40          # a real echo, not numerical noise
    level = {k: inten[k, near].max() for k in range(LINES)}
    echo = min(level[k] for k in present)
    for k in set(range(LINES)) - set(present):
        assert 20 * math.log10(level[k] / echo) < -20, (k, 20 * math.log10(level[k] / echo))
    # the same seabed in every line: its echo is the same whether the object is there or not
    assert np.ptp(20 * np.log10(seabed_peak)) < 0.5
    err = max(abs(e) for e in errors.values())
    contrast = max(20 * math.log10(level[k] / echo) for k in set(range(LINES)) - set(present))
    print(f"\nsidescan: {LINES} lines in {wall:.2f} s ({wall / LINES:.2f} s per line, serial); echo delay "
          f"{t_obj * 1e6:.2f} us, range cell {cell * 1e6:.1f} us ({C * cell / 2 * 1e3:.1f} mm); first-highlight "
          f"error {err * 1e6:.2f} us ({C * err / 2 * 1e3:.2f} mm, {err / cell:.3f} cell); absent lines "
          f"{contrast:.1f} dB below the echo")
    assert (d / "serial.png").stat().st_size > 5_000


def test_dask_run_of_8_lines_equals_the_serial_run_bit_for_bit(serial, tmp_path):
    pytest.importorskip("distributed")
    d, r, _ = serial
    t0 = time.perf_counter()
    rd = sidescan(parse_scene(SCENE), output=tmp_path / "dask.h5", workers=2, **OPTIONS)
    wall = time.perf_counter() - t0
    assert rd.complete and sorted(rd.lines_run) == list(range(LINES))
    with h5py.File(tmp_path / "dask.h5") as f:
        assert "LocalCluster of 2 worker processes" in f.attrs["scheduler"]
    np.testing.assert_array_equal(rd.intensity, r.intensity)
    assert_same_file(tmp_path / "dask.h5", d / "serial.h5")
    assert not (tmp_path / ".dask.h5.lines").exists()
    print(f"\nsidescan on a LocalCluster of 2 workers: {LINES} lines in {wall:.2f} s (cluster start included)")


def test_an_interrupted_run_resumes_to_the_same_file(serial, tmp_path):
    d, r, _ = serial
    out = tmp_path / "resumed.h5"

    def stop_after_3(k, done, total):
        if done == 3:
            raise KeyboardInterrupt("stopped after 3 lines")

    with pytest.raises(KeyboardInterrupt):
        sidescan(parse_scene(SCENE), output=out, scheduler="serial", on_line=stop_after_3, **OPTIONS)
    part = read_sidescan(out)                                    # what was computed, marked incomplete
    assert part.attrs["status"] == "interrupted" and not part.attrs["complete"]
    assert part.line_complete.tolist() == [True] * 3 + [False] * 5
    assert np.isnan(part.intensity[3:]).all() and np.isfinite(part.intensity[:3]).all()
    assert len(list((tmp_path / ".resumed.h5.lines").glob("line-*.h5"))) == 3
    assert not list(tmp_path.glob(".*tmp*"))
    ran = []
    rr = sidescan(parse_scene(SCENE), output=out, scheduler="serial",
                  on_line=lambda k, done, total: ran.append(k), **OPTIONS)
    assert ran == [3, 4, 5, 6, 7] and rr.lines_run == (3, 4, 5, 6, 7) and rr.complete
    assert_same_file(out, d / "serial.h5")
    assert not (tmp_path / ".resumed.h5.lines").exists()
    # all lines in the file: nothing runs again, and the processing can change without a rerun
    again = sidescan(parse_scene(SCENE), output=out, scheduler="serial", **{**OPTIONS, "matched_filter": False})
    assert again.lines_run == () and again.complete
    assert not np.array_equal(again.intensity, r.intensity)
