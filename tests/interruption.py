"""Running `stacktamp` in a child process and killing it with SIGKILL at a random moment, for
the kill-and-resume tests (issue 23)."""

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

REPOSITORY = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "import sys; from planner.cli import main; sys.exit(main())"]


def _environment(one_thread: bool = True) -> dict[str, str]:
    """This repository first on the path; one BLAS/torch thread unless told otherwise (the
    test machine's cores are shared)."""
    path = os.environ.get("PYTHONPATH")
    threads = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"} if one_thread else {}
    return {**os.environ, "PYTHONPATH": f"{REPOSITORY}{os.pathsep}{path}" if path
            else str(REPOSITORY), "MUJOCO_GL": "egl", **threads}


def run_cli(arguments: list[str], cwd: Path, timeout_s: float = 600,
            one_thread: bool = True) -> float:
    """Runs `stacktamp ARGUMENTS` to the end (asserting exit 0); returns its wall time."""
    start = time.monotonic()
    done = subprocess.run([*CLI, *arguments], cwd=cwd, env=_environment(one_thread),
                          timeout=timeout_s, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    return time.monotonic() - start


def kill_at(arguments: list[str], cwd: Path, full_run_s: float, fraction: float,
            progress: str | None = None) -> bool:
    """Starts `stacktamp ARGUMENTS` and SIGKILLs it after `fraction` of a full run's time
    (`full_run_s`), or, with `progress`, after `fraction` of what remains of it once a file
    matching that glob (under `cwd`) appears. Whether it was still running then (False: it
    finished first, exit 0 asserted)."""
    start = time.monotonic()
    child = subprocess.Popen([*CLI, *arguments], cwd=cwd, env=_environment(),
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    while progress and child.poll() is None and not any(cwd.glob(progress)):
        time.sleep(0.02)
    elapsed = time.monotonic() - start if progress else 0.0
    try:
        child.wait(timeout=fraction * max(full_run_s - elapsed, 0.0))
    except subprocess.TimeoutExpired:
        child.send_signal(signal.SIGKILL)
        child.wait()
        return True
    assert child.returncode == 0, child.stderr.read()[-3000:] if child.stderr else ""
    return False


def killed_then_resumed(arguments: list[str], cwd: Path, full_run_s: float, seed: int,
                        kills: int = 1, progress: str | None = None) -> list[float]:
    """Kills the command `kills` times at random moments, then reruns it to the end; returns
    the moments as fractions. Without `progress` a kill falls between 30 % and 90 % of a full
    run (`full_run_s`); with it, in the first half of what remains of a full run once the
    first partial result (a file matching `progress`) is there."""
    rng = random.Random(seed)
    moments = []
    for kill in range(kills):
        fraction = rng.uniform(0.0, 0.5) if progress else rng.uniform(0.3, 0.9)
        moments.append(round(fraction, 3))
        killed = kill_at(arguments, cwd, full_run_s, fraction, progress)
        assert killed or kill > 0, f"finished before the kill at {fraction:.2f} of a run"
        if not killed:  # a later kill came after the work was done: nothing left to resume
            break
    run_cli(arguments, cwd)
    return moments


def files_of(folder: Path) -> dict[str, bytes]:
    """Every file under `folder` by its relative path, with its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}
