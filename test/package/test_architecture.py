"""The layout's rules, read from the import graph (issue 7, docs/architecture.md).

- `rotor_diagnostics` (the monitor) never imports `rotor_rig_sim` (the rig);
- a `core` room imports no ROS, bag or plotting library;
- no import cycles between the package's modules (imports inside functions count too);
- no module over about 500 lines;
- the offline tools and the benchmarks run without rclpy.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("rotor_diagnostics", "rotor_rig_sim")
#: Libraries a `core` module must not import: ROS client and messages, bags, plotting, web.
ROS_LIBRARIES = ("rclpy", "std_msgs", "diagnostic_msgs", "rcl_interfaces", "rosgraph_msgs",
                 "std_srvs", "builtin_interfaces")
NOT_IN_CORE = ROS_LIBRARIES + ("rosbags", "matplotlib", "bokeh")
MAX_LINES = 520


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for pkg in PACKAGES for p in sorted((REPO / pkg).rglob("*.py"))}


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Every module `name` imports, anywhere in the file (absolute names)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{anchor}.{base}" if base else anchor
            if base == "__future__":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in MODULES else base)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def test_the_graph_was_read() -> None:
    assert "rotor_diagnostics.core.pipeline" in GRAPH and "rotor_rig_sim.core.simulator" in GRAPH
    assert "rotor_diagnostics.core.buffer" in GRAPH["rotor_diagnostics.core.pipeline"]


def test_the_monitor_never_imports_the_rig() -> None:
    offenders = {m: sorted(i for i in deps if i.split(".")[0] == "rotor_rig_sim")
                 for m, deps in GRAPH.items() if m.startswith("rotor_diagnostics")}
    assert not {m: d for m, d in offenders.items() if d}


def test_core_rooms_import_no_ros_bags_or_plotting() -> None:
    offenders = {m: sorted(i for i in deps if i.split(".")[0] in NOT_IN_CORE)
                 for m, deps in GRAPH.items() if ".core" in m}
    assert not {m: d for m, d in offenders.items() if d}


def _cycle() -> list[str] | None:
    """One import cycle among the package's modules, or None."""
    internal = {m: sorted(d for d in deps if d in GRAPH and d != m) for m, deps in GRAPH.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for d in internal[m]:
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state and (found := visit(d)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in internal:
        if m not in state and (found := visit(m)):
            return found
    return None


def test_the_dashboards_view_model_needs_no_ros() -> None:
    """rotor_diagnostics.dashboard (views, replay, controls, Bokeh page) runs without rclpy;
    only its node, rotor_diagnostics.ros.dashboard, wires it to ROS."""
    offenders = {m: sorted(i for i in deps if i.split(".")[0] in ROS_LIBRARIES)
                 for m, deps in GRAPH.items() if m.startswith("rotor_diagnostics.dashboard")}
    assert not {m: d for m, d in offenders.items() if d}


def test_no_import_cycles() -> None:
    # Parent-package edges (`a.b` imports `a`'s __init__ on the way) are not counted: a
    # package's __init__ may re-export its modules.
    assert _cycle() is None, " -> ".join(_cycle() or [])


def test_no_module_is_too_long() -> None:
    long = {m: n for m, p in MODULES.items()
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long


@pytest.mark.parametrize("module", ["rotor_diagnostics.tools.replay", "rotor_rig_sim.tools.evaluate",
                                    "rotor_rig_sim.tools.bifurcation", "rotor_rig_sim.tools.paper",
                                    "rotor_diagnostics.core.parameters"])
def test_offline_tools_load_without_rclpy(module: str) -> None:
    code = (f"import sys, {module}\n"
            "loaded = sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy')\n"
            "print(loaded)\nsys.exit(1 if loaded else 0)\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_the_checker_sees_a_planted_cycle_and_a_forbidden_import(tmp_path: Path) -> None:
    """The rules can fail: a cycle and a core importing rclpy are caught."""
    saved = dict(GRAPH)
    try:
        GRAPH["rotor_diagnostics.core.buffer"] = GRAPH["rotor_diagnostics.core.buffer"] | {
            "rotor_diagnostics.core.pipeline", "rclpy"}
        assert _cycle() is not None
        with pytest.raises(AssertionError):
            test_core_rooms_import_no_ros_bags_or_plotting()
    finally:
        GRAPH.clear()
        GRAPH.update(saved)
