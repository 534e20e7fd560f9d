"""A user's catalogue file for the tests of choose and its reports."""

from __future__ import annotations


def good_catalogue(folder):
    """A catalogue file ``mine.toml`` in ``folder`` holding one part that meets 10 °/s at the
    tests' design (60 µg/√Hz, 50 µg of bias, 50 ppm of scale factor), as a user writes it."""
    path = folder / "mine.toml"
    path.write_text('[[part]]\nname = "good part"\naxes = 3\nranges = ["16 g"]\n'
                    'source = "a test"\nnoise_density = { value = "60 ug/rtHz", spec = '
                    '"max" }\nbandwidth = { value = "1 kHz", spec = "max" }\n'
                    'bias_stability = { value = "50 ug", spec = "max" }\n'
                    'scale_factor_stability = { value = "50 ppm", spec = "max" }\n',
                    encoding="utf-8")
    return path
