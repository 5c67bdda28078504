"""Signal and image processing: pure numpy/scipy functions of (data, fs, axis), no Warp.

* ``.envelope`` -- the Hilbert envelope.
* ``.matched`` -- matched filter (pulse compression) by a replica.
* ``.gain`` -- time-varying gain for spreading and absorption.
* ``.beamform`` -- delay-and-sum: far-field beams, near-field focused images.
* ``.beam_pattern`` -- measured and analytic beam patterns, lobe width and levels.
* ``.noise`` -- seeded Gaussian noise, white or band-limited, at a given SNR.
* ``.images`` -- log-normalisation and histogram equalisation of fields.
* ``.cw`` -- the field at one frequency: steady state of a CW, transfer function of a pulse,
  transmission loss.

Bad arguments raise ``warpsonar.errors.SceneError``, a ``ValueError``, naming the argument.
See ``docs/processing.md`` for the formulas and conventions.
"""

from warpsonar.processing.beam_pattern import (BeamPattern, MainLobe, PatternFigures, SideLobes, array_factor_db,
                                               beam_pattern, first_side_lobes, main_lobe, measure_pattern,
                                               point_angles)
from warpsonar.processing.beamform import BeamTraces, FocusedImage, delay_and_sum, focus, plane_wave_delays
from warpsonar.processing.cw import line_source_reference, steady_state, transfer_function, transmission_loss
from warpsonar.processing.envelope import envelope
from warpsonar.processing.gain import time_varying_gain, tvg_gain
from warpsonar.processing.images import histogram_equalise, log_normalise
from warpsonar.processing.matched import matched_filter, replica_samples
from warpsonar.processing.noise import NoisyData, add_noise, gaussian_noise

__all__ = [
    "BeamPattern",
    "BeamTraces",
    "FocusedImage",
    "MainLobe",
    "NoisyData",
    "PatternFigures",
    "SideLobes",
    "add_noise",
    "array_factor_db",
    "beam_pattern",
    "delay_and_sum",
    "envelope",
    "first_side_lobes",
    "focus",
    "gaussian_noise",
    "histogram_equalise",
    "line_source_reference",
    "log_normalise",
    "main_lobe",
    "matched_filter",
    "measure_pattern",
    "plane_wave_delays",
    "point_angles",
    "replica_samples",
    "steady_state",
    "time_varying_gain",
    "transfer_function",
    "transmission_loss",
    "tvg_gain",
]
