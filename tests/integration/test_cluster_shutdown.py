"""A local Dask cluster starts and shuts down without a word on the user's terminal (issue 19): no CommClosedError
traceback from a worker's heartbeat meeting the closing scheduler, no warning about a taken dashboard port; a task's
error still reaches the caller, and the shutdown leaves the process's logging levels as they were."""

import os
import socket
import subprocess
import sys
from pathlib import Path

import mobilecosim

SCRIPT = r"""
import logging, sys, time
from mobilecosim.studies.parallel import run_on_cluster


def slow(x):
    time.sleep(0.2)
    return x


def bad(x):
    raise ValueError(f"task {x} failed")


if __name__ == "__main__":
    names = ("distributed", "distributed.worker", "distributed.nanny", "tornado", "asyncio")
    for rep in range(3):
        out = []
        run_on_cluster(slow, [(f"k{rep}-{i}", (i,)) for i in range(4)], out.append, workers=2)
        print("rep", rep, sorted(out), flush=True)
        if rep == 0:   # as the first cluster (silence_logs) left them; the shutdown must not change them
            levels = {n: logging.getLogger(n).level for n in names}
    print("--- a failing task (its worker reports it) ---", file=sys.stderr, flush=True)
    try:
        run_on_cluster(bad, [("bad-0", (7,))], print, workers=1)
    except ValueError as e:
        print("raised:", e, flush=True)
    after = {n: logging.getLogger(n).level for n in levels}
    print("levels restored:", after == levels, flush=True)
"""


def test_local_cluster_is_quiet_and_errors_still_propagate(tmp_path):
    (tmp_path / "run.py").write_text(SCRIPT)
    pkg_parent = str(Path(mobilecosim.__file__).resolve().parent.parent)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([pkg_parent] + [p for p in [os.environ.get("PYTHONPATH")] if p])}
    # hold the dashboard's default port, as another cluster on the machine would
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", 8787))
            s.listen()
        except OSError:
            pass  # already taken by something else: the same situation
        r = subprocess.run(
            [sys.executable, str(tmp_path / "run.py")],
            env=env,
            capture_output=True,
            text=True,
            check=False,
            timeout=600,
            cwd=tmp_path,
        )
    assert r.returncode == 0, r.stderr[-3000:]
    assert [ln for ln in r.stdout.splitlines() if ln.startswith("rep")] == [f"rep {i} [0, 1, 2, 3]" for i in range(3)]
    assert "raised: task 7 failed" in r.stdout
    assert "levels restored: True" in r.stdout
    quiet_part = r.stderr.split("--- a failing task")[0]
    assert quiet_part.strip() == "", quiet_part[-3000:]
