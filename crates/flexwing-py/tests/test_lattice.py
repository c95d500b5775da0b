"""The doublet lattice through the Python calls: the plant is the one the case's theory builds
(Roger's fit of the lattice's table), not Jones' strip lags, with no `aero` argument; it is
the CLI's `ase` plant of the same case bit for bit (same library call)."""

import json
import pathlib

import numpy as np

import flexwing

REPO = pathlib.Path(__file__).resolve().parents[3]
DLM = str(REPO / "examples" / "goland_wing_dlm.toml")


def test_lattice_plant_is_the_theorys_default(cli, tmp_path):
    p = flexwing.Model.load(DLM).plant(speed=150.0, modes=6)
    out = tmp_path / "plant.json"
    cli("ase", DLM, "--speed", 150.0, "--modes", 6, "--out", out, json_out=False)
    ref = json.loads(out.read_text())
    a = np.array(ref["a"])
    assert p.a.shape == a.shape
    np.testing.assert_array_equal(p.a, a)
    # Jones' lags asked for by name stay strip theory's: refused for the lattice.
    try:
        flexwing.Model.load(DLM).plant(speed=150.0, modes=6, aero="jones")
    except ValueError as e:
        assert "aero.theory" in str(e)
    else:
        raise AssertionError("Jones' lags on the lattice must be refused")
