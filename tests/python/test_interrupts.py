# Ctrl-C (SIGINT) stops a long call with KeyboardInterrupt within a fraction of a second; the GIL
# is released while the library works; progress= is called and may stop the call.
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import pdsgen

# Each takes seconds of CPU. The sampler reports progress every 4096 grid cells of its sweep,
# but not while it sets the grid up (about 0.5 s of CPU for these 2D tiles, and seconds at the
# start of a 3D sweep), so the signal is sent after 1 s of the child's CPU, in the sweep.
LONG_CALLS = {
    "sample": "pdsgen.sample(tile=(3000, 3000), radius=1.5)",
    "threshold": "pdsgen.mask('threshold', tile=(2048, 2048))",
    "mask_dots": "pdsgen.mask('dots', tile=(3000, 3000), radius=1.5, channels=2)",
    # Your own points: the call is all rasterizing (seconds for a 4096^2 distance map).
    "rasterize": "pdsgen.rasterize(__import__('numpy').random.default_rng(1).uniform("
                 "0, 4096, (200000, 2)), tile=(4096, 4096), kind='distance', radius=8)",
}


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_sigint_raises_keyboard_interrupt_quickly(call):
    # The child notes its CPU time when the signal arrives (the C-level handler writes to the
    # wakeup fd at once; a thread waits on it while the call runs without the GIL) and when the
    # call raises: the latency in the child's own CPU seconds, which a loaded machine does not
    # stretch as it stretches wall time.
    script = textwrap.dedent(f"""
        import os, signal, threading, time, pdsgen
        read, write = os.pipe()
        os.set_blocking(write, False)
        signal.set_wakeup_fd(write)
        arrived = []
        def wait():
            os.read(read, 1)
            arrived.append(time.process_time())
        waiter = threading.Thread(target=wait, daemon=True)
        waiter.start()
        print("ready", flush=True)
        try:
            {LONG_CALLS[call]}
        except KeyboardInterrupt:
            raised = time.process_time()
            # With every core busy, the waiter may run only after the call has raised.
            waiter.join(5)
            print("interrupted", raised - arrived[0], flush=True)
            raise
        print("finished", flush=True)
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
    assert child.stdout.readline() == "ready\n"
    while cpu_seconds(child.pid) < 1.0:
        time.sleep(0.01)
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    line = child.stdout.readline()  # when the call has raised, before interpreter teardown
    wall = time.perf_counter() - sent
    out, err = child.communicate(timeout=30)
    assert line.startswith("interrupted "), (line, out, err)
    cpu = float(line.split()[1])
    print(f"{call}: KeyboardInterrupt after {cpu * 1000:.0f} ms of CPU, {wall * 1000:.0f} ms")
    # Python ends an uncaught KeyboardInterrupt by the signal itself.
    assert "KeyboardInterrupt" in err and child.returncode == -signal.SIGINT
    # Signals are checked at the library's progress reports: every 4096 cells and 1024 visits
    # while sampling, every 4096 steps of a threshold mask, every image row while rasterizing
    # (each about a millisecond; 8-32 ms from signal to exception measured here, on a loaded
    # machine).
    assert cpu < 0.1
    assert wall < 5


def test_the_gil_is_released():
    ticks = 0
    started = threading.Event()
    done = threading.Event()

    def count():
        nonlocal ticks
        started.set()
        while not done.is_set():
            ticks += 1

    thread = threading.Thread(target=count)
    thread.start()
    started.wait()
    before = ticks
    pdsgen.sample(tile=(40, 40, 40), radius=1)
    during = ticks - before
    done.set()
    thread.join()
    # Released, the other thread counts freely: about 1.4e7 during this call here. A call that
    # holds the GIL (sum(range(6e7)), 2.3 s) lets it count under 1e5.
    assert during > 1_000_000, during


def test_progress_reports_fractions_up_to_one():
    seen = []
    pdsgen.sample(tile=(40, 40, 40), radius=1, progress=seen.append)
    assert seen and seen[-1] == 1.0
    assert all(0 <= a <= b <= 1 for a, b in zip(seen, seen[1:]))
    masks = []
    pdsgen.mask("threshold", tile=(512, 512), channels=2, progress=masks.append)
    assert masks[-1] == 1.0 and any(0.5 < f < 1 for f in masks)


def test_an_exception_in_progress_stops_the_call():
    calls = []

    def stop(fraction):
        calls.append(time.perf_counter())
        if fraction > 0.2:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        pdsgen.sample(tile=(3000, 3000), radius=1.5, progress=stop)
    assert time.perf_counter() - calls[-1] < 0.2
