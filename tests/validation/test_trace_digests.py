"""The shipped scenes and tile layouts give the traces stored in tests/data/trace_digests.json
(benchmarks/trace_digests.py, which also compares the long configurations): bit for bit on the
processor and Warp version that stored them, where the operator is unchanged. Elsewhere the
native row loops may be compiled with other instructions (fused multiply-adds, vector widths),
which moves float32 traces by rounding only: there every trace must stay within 1e-5 of its
peak of the stored one (rounding over a few thousand steps stays orders of magnitude below it;
any change to the operator moves the traces by far more)."""

import json
import sys

import numpy as np
import pytest

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import trace_digests  # noqa: E402

STORED = json.loads((trace_digests.DATA / "trace_digests.json").read_text())
TRACES = dict(np.load(trace_digests.DATA / "trace_digests.npz"))
QUICK = [c for c in trace_digests.CONFIGS if c[4]]


def test_every_configuration_is_stored():
    assert set(STORED["configs"]) == {c[0] for c in trace_digests.CONFIGS}
    assert set(TRACES) == {c[0] for c in QUICK}


@pytest.mark.parametrize("config", QUICK, ids=[c[0] for c in QUICK])
def test_traces_match_the_stored_digests(config):
    name, scene_key, layout, time_order, _ = config
    result = trace_digests.run_config(scene_key, layout, time_order)
    stored = {k: v for k, v in STORED["configs"][name].items() if k != "quick"}
    assert np.abs(result.receiver_pressure).max() > 0
    if STORED["machine"] == trace_digests.machine():
        same, how = trace_digests.compare(name, stored, TRACES[name], result)
        assert same, how
    else:
        ref = TRACES[name]
        assert result.receiver_pressure.shape == ref.shape and result.summary.steps == stored["steps"]
        peak = np.abs(ref).max(axis=1, keepdims=True)
        assert np.max(np.abs(result.receiver_pressure - ref) / peak) <= 1e-5
