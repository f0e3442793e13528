"""The GIL is released while quadframe works; progress is reported; Ctrl-C stops it."""

import _thread
import threading
import time

import pytest

import quadframe

# A quarter to half a second of simulation on this machine: 2.5 million
# steps.
LONG = dict(duration=25.0, dt=1e-5)
# Twice as many, so that the run lasts well past the 0.2 s the thread
# test needs to count its ticks in, however fast the step.
LONGER = dict(duration=25.0, dt=5e-6)


def test_a_python_thread_runs_during_a_long_simulate():
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=count)
    thread.start()
    time.sleep(0.05)
    before = ticks[0]
    started = time.monotonic()
    quadframe.simulate("spin", **LONGER)
    elapsed = time.monotonic() - started
    during = ticks[0] - before
    stop.set()
    thread.join()
    # With the GIL held the thread would not have ticked at all.
    assert elapsed > 0.2 and during >= 20, (elapsed, during)


def test_the_progress_callback_is_called_up_to_the_total():
    calls = []
    out = quadframe.simulate("spin", progress=lambda done, total: calls.append((done, total)), **LONG)
    n = len(out["t"])
    assert calls[-1] == (n, n)
    assert len(calls) >= 2
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))


def test_a_callback_that_raises_stops_the_run_with_its_exception():
    def fail(done, total):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        quadframe.simulate("spin", progress=fail, **LONG)


def test_ctrl_c_raises_keyboard_interrupt_soon():
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        quadframe.simulate("spin", duration=250.0, dt=1e-5)
    timer.join()
    assert time.monotonic() - started < 3.0


def test_ctrl_c_stops_a_render_with_the_frames_so_far_complete(tmp_path):
    import json

    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        quadframe.render("circle", size=(160, 90), fps=240, frames=tmp_path / "f")
    timer.join()
    manifest = json.loads((tmp_path / "f" / "manifest.json").read_text())
    assert manifest["interrupted"] is True
    assert 0 < manifest["frame_count"] < 240 * 10
