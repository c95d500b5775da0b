"""Ctrl-C (SIGINT) in long in-process calls: KeyboardInterrupt within about a second, not when
the call would have ended, and a sweep keeps the points it finished. Each case runs in a
subprocess of its own, which is interrupted while the call runs (a fresh interpreter also
makes its first array call the first of the process)."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

import flexwing
from conftest import GOLAND

# Seconds from SIGINT to the KeyboardInterrupt: a poll (50 ms) plus the point, condition or
# block of time steps in flight, on a loaded machine.
LATENCY_S = 3.0


def interrupted(code, after_s=1.5, timeout_s=LATENCY_S + 5.0):
    """Runs `code` in a fresh interpreter; it prints READY before its long call. SIGINT goes
    `after_s` later. Returns (the JSON the child printed last, seconds from SIGINT to its exit)."""
    child = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    try:
        line = child.stdout.readline()
        assert line.strip() == "READY", line + child.stderr.read()
        time.sleep(after_s)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=timeout_s)
        latency = time.monotonic() - sent
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        pytest.fail(f"no KeyboardInterrupt {timeout_s} s after SIGINT: the call ran on")
    assert child.returncode == 0, err
    return json.loads(out.strip().splitlines()[-1]), latency


def test_ctrl_c_stops_a_sweep_between_points_and_keeps_the_finished_ones():
    # About a minute of Goland flutter points on 2 threads uninterrupted.
    result, latency = interrupted(
        f"""
        import json, flexwing
        print("READY", flush=True)
        try:
            flexwing.sweep({GOLAND!r}, axes={{"segment.1.EI": "8e6:12e6:2000"}}, jobs=2, modes=4)
            print(json.dumps({{"finished": True}}))
        except KeyboardInterrupt as e:
            p = e.partial
            print(json.dumps({{"finished": False, "rows": p.to_dict("list"),
                               "notes": getattr(e, "__notes__", [])}}))
        """
    )
    assert not result["finished"]
    assert latency < LATENCY_S, latency
    part = pd.DataFrame(result["rows"])
    assert 2 <= len(part) < 2000
    assert list(part["point"]) == sorted(set(part["point"]))
    assert part["error"].isna().all() and part["flutter_speed_m_s"].notna().all()
    if sys.version_info >= (3, 11):
        assert f"interrupted with {len(part)} of 2000 points" in result["notes"][0]
    # The kept rows are whole: the same points swept again, uninterrupted, give them exactly.
    few = part.iloc[[0, len(part) // 2, len(part) - 1]]
    again = flexwing.sweep(GOLAND, axes={"segment.1.EI": list(few["segment.1.EI"])}, modes=4)
    for col in ["flutter_speed_m_s", "flutter_omega_rad_s", "divergence_speed_m_s"]:
        assert list(again[col]) == list(few[col]), col


def test_ctrl_c_stops_a_long_simulate():
    # Newmark on 60 000 DoFs: about a minute uninterrupted.
    result, latency = interrupted(
        """
        import json, flexwing
        m = flexwing.Model.paper_wing().with_set("segment.1.elements", 20000)
        print("READY", flush=True)
        try:
            m.simulate(inputs=["tip.v"], signals=["chirp:0:25:3"], outputs=["tip.v"],
                       dt=1e-4, method="newmark")
            print(json.dumps({"finished": True}))
        except KeyboardInterrupt:
            print(json.dumps({"finished": False}))
        """
    )
    assert not result["finished"]
    assert latency < LATENCY_S, latency


def test_ctrl_c_pending_at_the_first_array_is_a_keyboard_interrupt():
    # The interrupt arrives while the first call of the process runs in Rust; its arrays are
    # built after it, with the interrupt pending. numpy is loaded at import, not then (where
    # the pending interrupt made the import fail and the numpy crate panic).
    code = """
        import _thread, json, sys, threading, flexwing
        loaded = "numpy" in sys.modules
        m = flexwing.Model.paper_wing().with_set("segment.1.elements", 100000)
        threading.Timer(0.2, _thread.interrupt_main).start()
        try:
            m.modes(count=4)
            outcome = "returned"
        except KeyboardInterrupt:
            outcome = "KeyboardInterrupt"
        except BaseException as e:
            outcome = type(e).__name__ + ": " + str(e)
        print(json.dumps({"loaded": loaded, "outcome": outcome}))
    """
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    result = json.loads(p.stdout.strip().splitlines()[-1])
    assert result["outcome"] == "KeyboardInterrupt", result["outcome"]
    assert result["loaded"], "import flexwing did not load numpy's C API"
