"""UFF and MAC reference checks for flexwing's test-analysis correlation (tests/correlation.rs).

  check_uff.py read FILE.uff EXPECTED.json   pyuff reads a flexwing-written UFF file; every node
                                             coordinate, frequency and shape value must equal the
                                             expected value printed as flexwing prints it
                                             (%25.16e coordinates, %13.5e data: bit for bit in
                                             the printed precision).
  check_uff.py write DIR                      pyuff writes the edge-case files flexwing must read
                                             and DIR/truth.json with what they hold.
  check_uff.py mac SHAPES.json                MAC of the same shapes with numpy against flexwing's
                                             (max abs difference <= 1e-12).
"""
import json
import os
import sys

import numpy as np
import pyuff


def printed(x, fmt):
    return float(fmt % x)


def read(path, expected_path):
    with open(expected_path) as f:
        exp = json.load(f)
    sets = pyuff.UFF(path).read_sets()
    if isinstance(sets, dict):
        sets = [sets]
    types = [s["type"] for s in sets]
    assert types == [164, 2411] + [55] * len(exp["modes"]), types
    assert sets[0]["units_code"] == 1 and sets[0]["length"] == 1.0, sets[0]
    nodes = sets[1]
    for k, (label, x, y, z) in enumerate(exp["nodes"]):
        assert nodes["node_nums"][k] == label, (k, nodes["node_nums"][k], label)
        for got, want in ((nodes["x"][k], x), (nodes["y"][k], y), (nodes["z"][k], z)):
            assert got == printed(want, "%25.16e"), (label, got, want)
    worst = 0.0
    for m, d in zip(exp["modes"], sets[2:]):
        assert d["analysis_type"] == 2 and d["data_type"] == 2 and d["n_data_per_node"] == 3, d
        assert d["mode_n"] == m["mode_n"], (d["mode_n"], m["mode_n"])
        assert d["freq"] == printed(m["f_hz"], "%13.5e"), (d["freq"], m["f_hz"])
        assert list(d["node_nums"]) == [p[0] for p in m["z"]]
        for k, (label, v) in enumerate(m["z"]):
            assert d["r3"][k] == printed(v, "%13.5e"), (label, d["r3"][k], v)
            assert d["r1"][k] == 0.0 and d["r2"][k] == 0.0
            if v != 0.0:
                worst = max(worst, abs(d["r3"][k] - v) / abs(v))
    print(
        f"pyuff read {len(exp['nodes'])} nodes and {len(exp['modes'])} modes: every value equal "
        f"to its printed form; printed vs exact shapes, largest relative difference {worst:.2e}"
    )


def write(out):
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(7)
    truth = {}

    def nodes_set(labels, y, x):
        return pyuff.prepare_2411(
            node_nums=np.array(labels),
            def_cs=np.ones(len(labels), int),
            disp_cs=np.ones(len(labels), int),
            color=np.full(len(labels), 11),
            x=np.array(x, float),
            y=np.array(y, float),
            z=np.zeros(len(labels)),
            return_full_dict=True,
        )

    def real_mode(labels, f, z, n6=False, mode_n=1):
        n = len(labels)
        kw = dict(r4=np.zeros(n), r5=np.zeros(n), r6=np.zeros(n)) if n6 else {}
        return pyuff.prepare_55(
            model_type=1, analysis_type=2, data_ch=3 if n6 else 2, spec_data_type=8,
            data_type=2, n_data_per_node=6 if n6 else 3, node_nums=np.array(labels),
            r1=np.zeros(n), r2=np.zeros(n), r3=np.array(z, float), load_case=1,
            mode_n=mode_n, freq=f, modal_m=1.0, modal_damp_vis=0.0, modal_damp_his=0.0,
        )

    def complex_mode(labels, f, zc, mode_n=1):
        n = len(labels)
        s = -0.01 * 2 * np.pi * f + 1j * 2 * np.pi * f * np.sqrt(1 - 0.01**2)
        return pyuff.prepare_55(
            model_type=1, analysis_type=3, data_ch=2, spec_data_type=8, data_type=5,
            n_data_per_node=3, node_nums=np.array(labels), r1=np.zeros(n) + 0j,
            r2=np.zeros(n) + 0j, r3=np.array(zc, complex), load_case=1, mode_n=mode_n,
            eig=s, modal_a=0j, modal_b=0j,
        )

    def p13(v):
        return [printed(x, "%13.5e") for x in v]

    # (a) 164 in millimetres, non-contiguous labels, real modes, 3 values a node.
    labels = [10, 11, 20, 21, 35, 36]
    y_mm = [300.0, 300.0, 900.0, 900.0, 1500.0, 1500.0]
    x_mm = [-100.0, 150.0, -90.0, 140.0, -80.0, 130.0]
    z1 = rng.normal(size=6)
    z2 = rng.normal(size=6)
    u = pyuff.UFF(os.path.join(out, "mm_noncontiguous.uff"))
    u.write_sets(
        [
            pyuff.prepare_164(units_code=5, units_description="mm (milli newton)", temp_mode=1,
                              length=1000.0, force=1000.0, temp=1.0, temp_offset=273.15,
                              return_full_dict=True),
            nodes_set(labels, y_mm, x_mm),
            real_mode(labels, 7.5, z1, mode_n=1),
            real_mode(labels, 38.25, z2, mode_n=2),
        ],
        mode="overwrite",
    )
    truth["mm_noncontiguous"] = {
        "labels": labels, "y_m": [v / 1000 for v in y_mm], "x_m": [v / 1000 for v in x_mm],
        "f_hz": [printed(7.5, "%13.5e"), printed(38.25, "%13.5e")], "shapes": [p13(z1), p13(z2)],
    }

    # (b) no 164, 6 values a node (rotations zero), a point missing in mode 2, a node with no
    # data in any mode.
    labels = [1, 2, 3, 4, 99]
    y = [0.2, 0.2, 1.0, 1.0, 0.0]
    x = [-0.05, 0.1, -0.05, 0.1, 0.0]
    z1 = rng.normal(size=4)
    z2 = rng.normal(size=3)
    u = pyuff.UFF(os.path.join(out, "no164_missing.uff"))
    u.write_sets(
        [
            nodes_set(labels, y, x),
            real_mode(labels[:4], 5.0, z1, n6=True, mode_n=1),
            real_mode([1, 3, 4], 21.0, z2, n6=True, mode_n=2),
        ],
        mode="overwrite",
    )
    truth["no164_missing"] = {
        "labels": labels[:4], "y_m": y[:4], "x_m": x[:4], "f_hz": [5.0, 21.0],
        "shapes": [p13(z1), [printed(z2[0], "%13.5e"), None] + p13(z2[1:])],
    }

    # (c) complex modes: one nearly real (phase scatter 1e-3), one far from real.
    labels = [5, 6, 7]
    y = [0.5, 1.0, 1.5]
    x = [0.0, 0.0, 0.0]
    real = np.array([0.3, -0.7, 1.0])
    near = real * np.exp(1j * (0.4 + 1e-3 * np.array([1.0, -1.0, 0.5])))
    far = real * np.exp(1j * np.array([0.0, 0.8, -0.6]))
    u = pyuff.UFF(os.path.join(out, "complex.uff"))
    u.write_sets(
        [
            nodes_set(labels, y, x),
            complex_mode(labels, 12.0, near, mode_n=1),
            complex_mode(labels, 30.0, far, mode_n=2),
        ],
        mode="overwrite",
    )

    def realised(zc):
        # As pyuff prints and reads it, then normalised by the largest component.
        zc = np.array([printed(c.real, "%13.5e") + 1j * printed(c.imag, "%13.5e") for c in zc])
        k = np.argmax(np.abs(zc))
        return list((zc / zc[k]).real)

    def freq(f):
        s = -0.01 * 2 * np.pi * f + 1j * 2 * np.pi * f * np.sqrt(1 - 0.01**2)
        return abs(printed(s.real, "%13.5e") + 1j * printed(s.imag, "%13.5e")) / (2 * np.pi)

    truth["complex"] = {
        "labels": labels, "y_m": y, "x_m": x, "f_hz": [freq(12.0), freq(30.0)],
        "shapes": [realised(near), realised(far)], "far_from_real": [2],
    }

    # (d) dataset 15 nodes (the older single-line form).
    labels = [1, 3]
    z1 = [0.25, 1.0]
    u = pyuff.UFF(os.path.join(out, "nodes15.uff"))
    u.write_sets(
        [
            pyuff.prepare_15(node_nums=labels, def_cs=[0, 0], disp_cs=[0, 0], color=[0, 0],
                             x=[0.0, 0.05], y=[0.75, 1.5], z=[0.0, 0.0], return_full_dict=True),
            real_mode(labels, 9.0, z1, mode_n=1),
        ],
        mode="overwrite",
    )
    truth["nodes15"] = {
        "labels": labels, "y_m": [0.75, 1.5], "x_m": [0.0, 0.05], "f_hz": [9.0],
        "shapes": [p13(z1)],
    }

    # (e) an x translation: a direction flexwing does not model (refused).
    u = pyuff.UFF(os.path.join(out, "in_plane.uff"))
    d = real_mode([1, 2], 4.0, [0.5, 1.0])
    d["r1"] = np.array([0.0, 0.2])
    u.write_sets([nodes_set([1, 2], [0.5, 1.0], [0.0, 0.0]), d], mode="overwrite")

    with open(os.path.join(out, "truth.json"), "w") as f:
        json.dump(truth, f)
    print(f"pyuff {pyuff.__version__} wrote {len(truth) + 1} files to {out}")


def mac(path):
    with open(path) as f:
        d = json.load(f)
    a = np.array(d["test"], float)  # points x test modes
    b = np.array(d["model"], float)  # points x model modes
    ref = (a.T @ b) ** 2 / np.outer(np.sum(a * a, axis=0), np.sum(b * b, axis=0))
    got = np.array(d["mac"], float)
    diff = np.max(np.abs(ref - got))
    print(f"MAC {ref.shape[0]}x{ref.shape[1]}: numpy vs flexwing max |difference| {diff:.2e}")
    assert diff <= 1e-12, diff


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "read":
        read(sys.argv[2], sys.argv[3])
    elif cmd == "write":
        write(sys.argv[2])
    elif cmd == "mac":
        mac(sys.argv[2])
    else:
        sys.exit(f"unknown command {cmd}")
