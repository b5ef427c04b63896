"""Long C++ calls run without the GIL and Ctrl-C (SIGINT) interrupts them: a simulation that
would run for hours, and a rigidity analysis of a large framework, each in a child Python that
is sent SIGINT once the call has started, end in KeyboardInterrupt. The child's other thread
runs Python code during the call, which it could not while the call held the GIL."""
import signal
import subprocess
import sys
import textwrap

import pytest

from conftest import SCENARIOS

CHILD = textwrap.dedent("""
    import sys, threading, time
    import sextant
    calling = False
    def tick():
        # Runs only while the main thread's call has let go of the GIL: tells the parent, which
        # then sends SIGINT.
        ticks = 0
        while True:
            time.sleep(0.01)
            if calling:
                ticks += 1
                if ticks == 20:
                    print("running", flush=True)
    threading.Thread(target=tick, daemon=True).start()
    {setup}
    try:
        calling = True
        {call}
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(0)
    print("finished", flush=True)
""")

CALLS = {
    # 10^6 s of a 3-D quadrilateral: hours of work.
    "simulate": ("", "sextant.simulate(dict(name='long', formation=__import__('os').path.join("
                f"{SCENARIOS!r}, '..', 'formations', 'fig5_quad_3d.yaml'), "
                "integration=dict(dt=0.01, duration=1e6, record_every=100000)))"),
    # The exact rank and the components of a large random framework.
    "analyze": ("f = sextant.generate.henneberg(100000, 3, 1)", "sextant.analyze(f)"),
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_ctrl_c_interrupts_a_long_call(name):
    setup, call = CALLS[name]
    child = subprocess.Popen([sys.executable, "-c", CHILD.format(setup=setup, call=call)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # A call holding the GIL would never let the other thread say so: the test then fails
        # at communicate()'s bound instead of hanging.
        line = child.stdout.readline().strip()
        assert line == "running", (line, child.stderr.read() if child.poll() is not None else "")
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=120)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 0, (out, err)
    assert out.split() == ["interrupted"], (out, err)
