"""Session-wide test setup: DDS isolation, import path, and a subprocess helper.

The ROS environment is set at import time, before any test module imports rclpy, so every
participant this session creates (in-process or in a subprocess) talks only to this
machine and only on this session's domain:

- ``ROS_DOMAIN_ID``: random in 1..101 per session, unless already set (CI may pin it);
- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``;
- ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp`` (the one RMW the pinned wheels provide).

Fixture ``spawn_process`` starts executables (``.venv/bin/<name>`` or ``python -m module``)
with that environment and stops them at teardown.
"""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent

if "ROS_DOMAIN_ID" not in os.environ:
    os.environ["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(1, 101))
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
# Deprecated in Jazzy in favour of the discovery range; setting both only adds a warning.
os.environ.pop("ROS_LOCALHOST_ONLY", None)

if str(REPO_ROOT) not in sys.path:
    sys.path.insert(0, str(REPO_ROOT))

#: Seconds a spawned process gets to exit after SIGINT before it is killed.
SIGINT_GRACE_S = 5.0
#: Characters of a spawned process's log printed at teardown (shown for failed tests).
LOG_TAIL_CHARS = 4000


def _script_dirs() -> list[Path]:
    """Directories searched for a bare executable name, in order."""
    dirs = [Path(sys.executable).parent, REPO_ROOT / ".venv" / "bin"]
    unique: list[Path] = []
    for directory in dirs:
        if directory not in unique:
            unique.append(directory)
    return unique


def resolve_command(args: list[str]) -> list[str]:
    """Turn ``spawn`` arguments into a command line.

    Args:
        args: ``["-m", "package.module", *argv]`` runs the module with this interpreter;
            ``[name, *argv]`` runs ``name`` from this venv's ``bin`` (then ``PATH``);
            a path containing ``/`` is used as it is.

    Returns:
        The argument vector for ``subprocess.Popen``.

    Raises:
        ValueError: ``args`` is empty or ``-m`` has no module.
        FileNotFoundError: no executable of that name exists.
    """
    if not args:
        raise ValueError("spawn needs at least the executable or '-m module'")
    first, rest = args[0], list(args[1:])
    if first == "-m":
        if not rest:
            raise ValueError("spawn(['-m']) needs a module name after '-m'")
        return [sys.executable, "-m", *rest]
    if "/" in first:
        return [first, *rest]
    for directory in _script_dirs():
        candidate = directory / first
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return [str(candidate), *rest]
    found = shutil.which(first)
    if found is None:
        searched = ", ".join(str(d) for d in _script_dirs())
        raise FileNotFoundError(
            f"executable {first!r} not found in {searched} or on PATH; run `make venv`"
        )
    return [found, *rest]


def subprocess_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """The environment for spawned processes: this session's ROS settings and venv.

    Args:
        extra: variables to add or override.

    Returns:
        A new environment mapping.
    """
    env = dict(os.environ)
    bin_dirs = [str(d) for d in _script_dirs()]
    env["PATH"] = os.pathsep.join([*bin_dirs, env.get("PATH", "")])
    python_path = env.get("PYTHONPATH", "")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT), python_path) if p)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "0")
    if extra:
        env.update(extra)
    return env


def _signal_group(proc: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to the process group of ``proc`` (its own session), if still there."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


def stop_process(proc: subprocess.Popen, grace_s: float = SIGINT_GRACE_S) -> int:
    """Stop ``proc``: SIGINT, wait up to ``grace_s``, then SIGKILL.

    Args:
        proc: a process started by ``spawn`` (leader of its own process group).
        grace_s: seconds to wait for a clean exit after SIGINT.

    Returns:
        The process's exit code.
    """
    if proc.poll() is None:
        _signal_group(proc, signal.SIGINT)
        try:
            proc.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            _signal_group(proc, signal.SIGKILL)
            proc.wait()
    # Children left behind in the group (if any) go too.
    _signal_group(proc, signal.SIGKILL)
    return proc.returncode


@pytest.fixture
def spawn_process(
    tmp_path: Path,
) -> Iterator[Callable[..., subprocess.Popen]]:
    """Start executables with the session's ROS environment; stop them at teardown.

    ``spawn(args, *, env=None, cwd=None)`` returns the ``subprocess.Popen``. stdout and
    stderr go together to a log file, ``proc.log_path`` (a ``Path``); read it with
    ``proc.log_path.read_text()``. At teardown every process still running gets SIGINT,
    then SIGKILL after ``SIGINT_GRACE_S`` seconds; the tail of each log is printed, so a
    failing test shows what its nodes said.

    Examples:
        ``proc = spawn(["rig_sim", "--ros-args", "-p", "speed_rpm:=3000.0"])``
        ``proc = spawn(["-m", "rotor_diagnostics.tools.replay", str(bag_path)])``
    """
    started: list[subprocess.Popen] = []
    logs = []

    def spawn(
        args: list[str],
        *,
        env: dict[str, str] | None = None,
        cwd: str | os.PathLike[str] | None = None,
    ) -> subprocess.Popen:
        command = resolve_command(list(args))
        name = Path(command[0]).name if command[1:2] != ["-m"] else command[2]
        log_path = tmp_path / f"proc{len(started)}_{name.replace('/', '_')}.log"
        log = open(log_path, "w", encoding="utf-8")  # closed at teardown
        logs.append(log)
        proc = subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            env=subprocess_env(env),
            cwd=str(cwd) if cwd is not None else str(REPO_ROOT),
            start_new_session=True,
        )
        proc.log_path = log_path  # type: ignore[attr-defined]
        started.append(proc)
        return proc

    yield spawn

    for proc in reversed(started):
        code = stop_process(proc)
        tail = proc.log_path.read_text(errors="replace")[-LOG_TAIL_CHARS:]
        print(f"--- {' '.join(proc.args)} (exit {code}) ---\n{tail}")
    for log in logs:
        log.close()
