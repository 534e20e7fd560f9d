"""Arrays from TOML and CSV files, and bad array files refused with the file named."""

import numpy as np
import pytest

from gfimu_design.cli import main
from gfimu_design.io.array_files import load_array
from gfimu_design.io.design_input import designs
from gfimu_design.physics.array import six_axis
from gfimu_design.physics.builtin_layouts import layout


def test_array_from_toml_and_csv(tmp_path):
    toml = tmp_path / "unit.toml"
    rows = ", ".join(f'["{x * 150:.6f} mm", "{y * 150:.6f} mm", "{z * 150:.6f} mm"]'
                     for x, y, z in layout("nine", 1.0).positions)
    axes = ", ".join(f"[{x:.12f}, {y:.12f}, {z:.12f}]" for x, y, z in layout("nine", 1.0).axes)
    toml.write_text(f"[array]\npositions = [{rows}]\naxes = [{axes}]\n", "utf-8")
    from_toml = load_array(toml)
    assert from_toml.size == 9 and from_toml.lever_arm == pytest.approx(0.15, rel=1e-9)
    csv = tmp_path / "unit.csv"
    lam, mu = six_axis(1.0).angles()
    csv.write_text("x_m,y_m,z_m,lambda_rad,mu_rad\n" + "".join(
        f"{p[0]},{p[1]},{p[2]},{a},{b}\n" for p, a, b in zip(six_axis(0.2).positions, lam, mu)),
        "utf-8")
    from_csv = load_array(csv)
    np.testing.assert_allclose(from_csv.axes, six_axis(1.0).axes, atol=1e-12)
    points = designs({"array": str(csv)})
    assert points.lever_arm[0] == pytest.approx(0.2) and points.convention == "paper"


@pytest.mark.parametrize("body, message", [
    ("[array]\npositions = [[0.1, 0, 0]]\naxes = [[1, 0, 0]]\n", "at least 6 accelerometers"),
    ('[array]\npositions = [["1 mg", 0, 0]]\naxes = [[1, 0, 0]]\n', "array.positions: expected"),
    ("[array]\npositions = [[0.1, 0, 0]]\n", "axes, or lambda and mu"),
])
def test_bad_array_files_exit_2(tmp_path, capsys, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body, "utf-8")
    assert main(["requirements", "--array", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and str(path) in err
