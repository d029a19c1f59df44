"""Process control: start executables as ``ros2 run`` would, stop them, collect output.

Every process starts in its own session (``setsid``, so it leads its own process group)
with this session's ROS environment (:func:`subprocess_env`); it is stopped by signalling
the whole group, so the children a console script starts go with it.

- :class:`ProcessSet` (the ``spawn_process`` fixture): long-running nodes, output to a log
  file (``proc.log_path``), stopped with SIGINT then SIGKILL at teardown;
- :func:`interrupt`: SIGINT/SIGTERM/SIGKILL to a running process's group, then wait;
- :func:`run`: a command-line tool run to completion, stdout and stderr captured.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
from pathlib import Path
from typing import IO

from support.paths import REPO_ROOT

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


def subprocess_env(extra: dict[str, str] | None = None,
                   unset: tuple[str, ...] = ()) -> dict[str, str]:
    """The environment for spawned processes: this session's ROS settings and venv.

    Args:
        extra: variables to add or override.
        unset: variables to remove (e.g. ``ROS_DOMAIN_ID`` for a tool that picks its own).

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
    for name in unset:
        env.pop(name, None)
    return env


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now (for servers a test starts)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def signal_group(proc: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to the process group of ``proc`` (its own session), if still there."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


def interrupt(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout_s: float = 15.0) -> int:
    """Send ``sig`` to the group of a running ``proc`` and wait for it; its exit code."""
    os.killpg(proc.pid, sig)
    return proc.wait(timeout=timeout_s)


def stop_process(proc: subprocess.Popen, grace_s: float = SIGINT_GRACE_S) -> int:
    """Stop ``proc``: SIGINT, wait up to ``grace_s``, then SIGKILL.

    Args:
        proc: a process started by ``spawn`` (leader of its own process group).
        grace_s: seconds to wait for a clean exit after SIGINT.

    Returns:
        The process's exit code.
    """
    if proc.poll() is None:
        signal_group(proc, signal.SIGINT)
        try:
            proc.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            signal_group(proc, signal.SIGKILL)
            proc.wait()
    # Children left behind in the group (if any) go too.
    signal_group(proc, signal.SIGKILL)
    return proc.returncode


def run(args: list[str], *, timeout_s: float = 300.0, env: dict[str, str] | None = None,
        unset: tuple[str, ...] = (), cwd: str | os.PathLike[str] | None = None
        ) -> subprocess.CompletedProcess:
    """Run a command-line tool to completion; stdout and stderr captured as text.

    ``args`` as for :func:`resolve_command` (``["-m", "rotor_diagnostics.tools.replay", ...]``
    or ``["replay", ...]``). The tool runs in its own session with :func:`subprocess_env`;
    on a timeout its whole group is killed before ``TimeoutExpired`` propagates.
    """
    proc = subprocess.Popen(resolve_command(list(args)), stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=subprocess_env(env, unset),
                            cwd=str(cwd) if cwd is not None else str(REPO_ROOT),
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        signal_group(proc, signal.SIGKILL)
        proc.communicate()
        raise
    finally:
        signal_group(proc, signal.SIGKILL)   # nothing it started outlives it
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


class ProcessSet:
    """Long-running processes of one test; :meth:`stop_all` at teardown.

    ``spawn(args, *, env=None, cwd=None)`` returns the ``subprocess.Popen``. stdout and
    stderr go together to a log file, ``proc.log_path`` (a ``Path``); read it with
    ``proc.log_path.read_text()``. :meth:`stop_all` gives every process still running
    SIGINT, then SIGKILL after ``SIGINT_GRACE_S`` seconds, and prints the tail of each
    log, so a failing test shows what its nodes said.
    """

    def __init__(self, log_dir: Path):
        self.log_dir = log_dir
        self.started: list[subprocess.Popen] = []
        self._logs: list[IO[str]] = []

    def spawn(self, args: list[str], *, env: dict[str, str] | None = None,
              cwd: str | os.PathLike[str] | None = None) -> subprocess.Popen:
        command = resolve_command(list(args))
        name = Path(command[0]).name if command[1:2] != ["-m"] else command[2]
        log_path = self.log_dir / f"proc{len(self.started)}_{name.replace('/', '_')}.log"
        log = open(log_path, "w", encoding="utf-8")  # closed in stop_all
        self._logs.append(log)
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
        self.started.append(proc)
        return proc

    __call__ = spawn

    def stop_all(self) -> None:
        for proc in reversed(self.started):
            code = stop_process(proc)
            tail = proc.log_path.read_text(errors="replace")[-LOG_TAIL_CHARS:]
            print(f"--- {' '.join(proc.args)} (exit {code}) ---\n{tail}")
        for log in self._logs:
            log.close()
