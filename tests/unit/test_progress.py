"""The progress line: no rate or ETA from the compiling first chunk, an ETA once it has a rate."""
import io

from afpform.solver import run as run_mod


class _Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_progress_no_eta_from_the_compiling_chunk(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(run_mod.time, "perf_counter", clock)
    out = io.StringIO()
    prog = run_mod.Progress(100.0, True, stream=out)
    prog.compiling()
    assert "compiling" in out.getvalue()
    # the first chunk: 60 s of compiling for 1 % of the run
    clock.now = 60.0
    prog.update(1.0, 100, 0.01, force=True)
    first = out.getvalue().splitlines()[-1]
    assert "ETA" not in first and "steps/s" not in first
    # 10 s later, 10 % more of the run at 100 steps/s: ETA = 10 s * 89 / 10 = 89 s
    clock.now = 70.0
    prog.update(11.0, 1100, 0.01, force=True)
    line = out.getvalue().splitlines()[-1]
    assert "100 steps/s" in line
    assert "ETA 89 s" in line


def test_progress_waits_for_a_rate_worth_quoting(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(run_mod.time, "perf_counter", clock)
    out = io.StringIO()
    prog = run_mod.Progress(1000.0, True, stream=out)
    prog.update(1.0, 10, 0.1, force=True)           # the first chunk returns
    clock.now = 0.5                                  # under MIN_RATE_WALL_S: no rate yet
    prog.update(2.0, 20, 0.1, force=True)
    assert "steps/s" not in out.getvalue().splitlines()[-1]
    clock.now = 3.0                                  # a rate, but 0.3 % of the run: no ETA
    prog.update(4.0, 40, 0.1, force=True)
    line = out.getvalue().splitlines()[-1]
    assert "steps/s" in line and "ETA" not in line
