"""`record` and `replay` CLIs: live recording in the session's isolated DDS domain, offline
replay, republishing, damaged bags and bags without probe data."""

from __future__ import annotations

import array
import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String

from rotor_diagnostics.bags.errors import BagDamaged
from rotor_diagnostics.bags import (
    TYPESTORE,
    BagReader,
    BagWriter,
    decode_probe_block,
    probe_message,
    read_probe_blocks,
    sim_ns,
)
from rotor_diagnostics.ros.record import StampClock
from rotor_diagnostics.tools.replay import ReplayResult, main as replay_main, run_offline
from rotor_diagnostics.core.stream import ProbeBlock, encode
from test_bags import damage_sqlite, make_block, ros2_record_bag, storage_file

REPO = Path(__file__).resolve().parent.parent


def ros_block(block: ProbeBlock) -> Float64MultiArray:
    """An rclpy probe message, built the way interfaces.md says (array.array payload)."""
    label, k, n, data = encode(block)
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=k, stride=k * n),
                      MultiArrayDimension(label="sample", size=n, stride=n)]
    msg.data = array.array("d", data.tobytes())
    return msg


@pytest.fixture
def node() -> Iterator[Node]:
    context = Context()
    rclpy.init(context=context)
    test_node = rclpy.create_node("bag_test_peer", context=context)
    yield test_node
    test_node.destroy_node()
    rclpy.shutdown(context=context)


def wait_for(cond: Callable[[], bool], timeout_s: float, what: str) -> None:
    end = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(0.02)


def interrupt(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout_s: float = 15.0) -> int:
    os.killpg(proc.pid, sig)
    return proc.wait(timeout=timeout_s)


# ------------------------------------------------------------------ CDR compatibility


def test_rclpy_serialised_bytes_are_what_bags_store() -> None:
    block = make_block(3)
    raw = serialize_message(ros_block(block))
    assert raw[:4] == b"\x00\x01\x00\x00"  # CDR little endian encapsulation header
    got = decode_probe_block(raw)
    np.testing.assert_array_equal(got.displacement_um, block.displacement_um)
    ours = TYPESTORE.serialize_cdr(probe_message(block), "std_msgs/msg/Float64MultiArray")
    back = deserialize_message(bytes(ours), Float64MultiArray)
    assert back.layout.dim[0].label == ros_block(block).layout.dim[0].label
    np.testing.assert_array_equal(np.frombuffer(back.data, dtype=np.float64),
                                  encode(block)[3])


# ------------------------------------------------------------------ stamps


def test_stamp_clock_prefers_clock_then_probes_then_wall() -> None:
    now = [0]
    clock = StampClock(grace_s=2.0, wall_ns=lambda: now[0])
    assert clock.stamp() is None  # undecided: the message is held
    now[0] = 10**9
    assert clock.stamp() is None  # 1 s after the first message: still held
    clock.observe_probe(5_000)
    assert (clock.source, clock.stamp()) == ("probes", 5_000)
    clock.observe_clock(7_000)
    clock.observe_probe(9_000)  # /clock wins once it was seen
    assert (clock.source, clock.stamp()) == ("clock", 7_000)
    wall = StampClock(grace_s=2.0, wall_ns=lambda: now[0])
    assert wall.stamp() is None
    now[0] = 3 * 10**9
    assert (wall.stamp(), wall.source) == (3 * 10**9, "wall")
    wall.observe_clock(1)  # a late /clock does not make the bag jump back in time
    assert wall.stamp() == 3 * 10**9


# ------------------------------------------------------------------ record CLI


def test_record_captures_published_messages(tmp_path: Path, node: Node,
                                            spawn_process: Callable[..., subprocess.Popen]) -> None:
    bag = tmp_path / "live"
    proc = spawn_process(["-m", "rotor_diagnostics.ros.record", "-o", str(bag)])
    probes = node.create_publisher(Float64MultiArray, "rotor/probes", qos_profile_sensor_data)
    state = node.create_publisher(DiagnosticArray, "rotor/rig_state", 10)
    condition = node.create_publisher(String, "rotor/condition", 10)
    wait_for(lambda: all(p.get_subscription_count() > 0 for p in (probes, state, condition)),
             20.0, "the recorder to subscribe")
    time.sleep(1.5)  # the recorder's side of discovery, so the first samples are not lost
    blocks = [make_block(i, t0=100.0) for i in range(40)]
    for i, block in enumerate(blocks):
        probes.publish(ros_block(block))
        state.publish(DiagnosticArray())
        if i % 10 == 0:
            condition.publish(String(data=f"c{i}"))
        time.sleep(0.01)
    time.sleep(1.0)
    assert interrupt(proc) == 0
    log = proc.log_path.read_text()
    assert "Traceback" not in log and "record: wrote 84 messages" in log

    with BagReader(bag) as reader:
        topics = reader.topics
        assert {n: (t.msgtype, t.count) for n, t in topics.items()} == {
            "/rotor/probes": ("std_msgs/msg/Float64MultiArray", 40),
            "/rotor/rig_state": ("diagnostic_msgs/msg/DiagnosticArray", 40),
            "/rotor/condition": ("std_msgs/msg/String", 4)}
        assert topics["/rotor/probes"].qos[0].reliability.name == "BEST_EFFORT"
        assert topics["/rotor/rig_state"].qos[0].reliability.name == "RELIABLE"
        messages = list(reader.messages())
    got = [m for m in messages if m.topic == "/rotor/probes"]
    assert [m.stamp_ns for m in got] == [sim_ns(b.time_s[-1]) for b in blocks]
    for m, block in zip(got, blocks):
        np.testing.assert_array_equal(decode_probe_block(m.data).displacement_um,
                                      block.displacement_um)
    # Every other message carries the sim time of the probe blocks (no /clock here).
    assert all(sim_ns(100.0) <= m.stamp_ns <= sim_ns(blocks[-1].time_s[-1]) for m in messages)
    assert [m.decode().data for m in messages if m.topic == "/rotor/condition"] == \
        ["c0", "c10", "c20", "c30"]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["custom_data"] == {"rotor_monitoring.stamps": "probes"}
    assert info["storage_identifier"] == "mcap"


def test_record_stamps_with_clock_sqlite_and_sigterm(
        tmp_path: Path, node: Node, spawn_process: Callable[..., subprocess.Popen]) -> None:
    bag = tmp_path / "clocked"
    proc = spawn_process(["-m", "rotor_diagnostics.ros.record", "-o", str(bag), "-s", "sqlite3",
                          "/clock", "rotor/rig_state"])
    clock = node.create_publisher(Clock, "/clock", 10)
    state = node.create_publisher(DiagnosticArray, "rotor/rig_state", 10)
    wait_for(lambda: clock.get_subscription_count() > 0 and state.get_subscription_count() > 0,
             20.0, "the recorder to subscribe")
    time.sleep(1.5)
    tick = Clock()
    tick.clock.sec, tick.clock.nanosec = 50, 250_000_000
    clock.publish(tick)
    time.sleep(0.5)
    for _ in range(5):
        state.publish(DiagnosticArray())
    time.sleep(1.0)
    assert interrupt(proc, signal.SIGTERM) == 0
    assert (bag / "metadata.yaml").exists()
    with BagReader(bag) as reader:
        assert storage_file(bag).suffix == ".db3"
        states = list(reader.messages(["rotor/rig_state"]))
        clocks = list(reader.messages(["/clock"]))
    assert len(states) == 5 and len(clocks) == 1
    assert {m.stamp_ns for m in states + clocks} == {50_250_000_000}


def test_record_in_a_namespace_stores_qualified_names(
        tmp_path: Path, node: Node, spawn_process: Callable[..., subprocess.Popen]) -> None:
    bag = tmp_path / "ns"
    proc = spawn_process(["-m", "rotor_diagnostics.ros.record", "-o", str(bag),
                          "--ros-args", "-r", "__ns:=/rig2"])
    probes = node.create_publisher(Float64MultiArray, "/rig2/rotor/probes",
                                   qos_profile_sensor_data)
    diagnostics = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
    wait_for(lambda: probes.get_subscription_count() > 0 and
             diagnostics.get_subscription_count() > 0, 20.0, "the recorder to subscribe")
    time.sleep(1.5)
    for i in range(10):
        probes.publish(ros_block(make_block(i)))
        time.sleep(0.01)
    diagnostics.publish(DiagnosticArray())
    time.sleep(1.0)
    assert interrupt(proc) == 0
    with BagReader(bag) as reader:
        assert {n: t.count for n, t in reader.topics.items()} == {
            "/rig2/rotor/probes": 10, "/diagnostics": 1}
    assert len(list(read_probe_blocks(bag))) == 10  # the relative name finds /rig2/...


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_killed_recorder_leaves_a_readable_prefix(
        tmp_path: Path, node: Node, spawn_process: Callable[..., subprocess.Popen],
        storage: str) -> None:
    """SIGKILL (no clean stop): what was flushed reads back, then BagDamaged or the end."""
    bag = tmp_path / "killed"
    proc = spawn_process(["-m", "rotor_diagnostics.ros.record", "-o", str(bag), "-s", storage,
                          "rotor/probes"])
    probes = node.create_publisher(Float64MultiArray, "rotor/probes", qos_profile_sensor_data)
    wait_for(lambda: probes.get_subscription_count() > 0, 20.0, "the recorder to subscribe")
    time.sleep(1.5)
    for i in range(150):  # 2.4 MB: several 1 MiB MCAP chunks
        probes.publish(ros_block(make_block(i)))
        time.sleep(0.005)
    time.sleep(2.5)  # the recorder flushes once a second
    assert interrupt(proc, signal.SIGKILL) == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    got: list[ProbeBlock] = []
    try:
        got.extend(read_probe_blocks(bag))
    except BagDamaged as exc:
        assert "bag is damaged, reading stopped after" in str(exc)
    assert len(got) >= 60
    for i, block in enumerate(got):
        np.testing.assert_array_equal(block.displacement_um, make_block(i).displacement_um)


def test_record_refuses_existing_output(tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    out = subprocess.run([sys.executable, "-m", "rotor_diagnostics.ros.record", "-o",
                          str(tmp_path / "taken")], capture_output=True, text=True, timeout=60,
                         cwd=REPO)
    assert out.returncode == 2
    assert out.stderr.strip() == f"record: {tmp_path / 'taken'} exists already, not overwriting."


# ------------------------------------------------------------------ replay, offline


class ScriptedPipeline:
    """Test double: says `normal`, then `oil_whirl` from sim time 0.5 s on."""

    def process(self, block: ProbeBlock) -> SimpleNamespace | None:
        t = float(block.time_s[-1])
        if t < 0.1:
            return None  # still filling its window
        whirl = t >= 0.5
        status = SimpleNamespace(name="rotor_diagnostics: oil whirl", level=b"\x01" if whirl
                                 else b"\x00", message="sub-synchronous whirl" if whirl else "ok",
                                 values={"ratio_to_1x": "0.46", "amplitude_um": "40.0"})
        return SimpleNamespace(time_s=t, condition="oil_whirl" if whirl else "normal",
                               statuses=[status])


def write_blocks(path: Path, count: int, storage: str = "mcap") -> Path:
    with BagWriter(path, storage) as writer:
        for i in range(count):
            writer.write_probe_block(make_block(i))
    return path


def test_timeline_from_pipeline_and_reports(tmp_path: Path) -> None:
    bag = write_blocks(tmp_path / "bag", 50)  # 0 .. 1 s
    result = run_offline(bag, ScriptedPipeline(), progress=False)
    assert result.blocks == 50 and result.stopped is None
    assert [(round(c.time_s, 4), c.previous, c.condition) for c in result.changes] == [
        (0.1199, None, "normal"), (0.5199, "normal", "oil_whirl")]
    assert result.changes[0].evidence == []
    ev = result.changes[1].evidence[0]
    assert (ev.check, ev.level, ev.values["ratio_to_1x"]) == (
        "rotor_diagnostics: oil whirl", "WARN", "0.46")
    text = result.text()
    assert "normal -> oil_whirl" in text and "ratio_to_1x=0.46" in text

    result.save(tmp_path / "t.json")
    saved = json.loads((tmp_path / "t.json").read_text())
    assert saved["changes"][1]["condition"] == "oil_whirl"
    assert saved["changes"][1]["evidence"][0]["values"]["amplitude_um"] == "40.0"
    result.save(tmp_path / "t.csv")
    rows = list(csv.DictReader((tmp_path / "t.csv").open()))
    assert [r["condition"] for r in rows] == ["normal", "oil_whirl"]
    assert json.loads(rows[1]["values"])["ratio_to_1x"] == "0.46"
    with pytest.raises(ValueError, match="json or .csv"):
        ReplayResult("x").save(tmp_path / "t.txt")

    window = run_offline(bag, ScriptedPipeline(), start_s=0.6, end_s=0.8, progress=False)
    assert window.blocks == 10 and [c.condition for c in window.changes] == ["oil_whirl"]


def test_timeline_of_damaged_bag_stops_with_the_damage(tmp_path: Path) -> None:
    bag = write_blocks(tmp_path / "bag", 150)
    data = storage_file(bag).read_bytes()
    storage_file(bag).write_bytes(data[: len(data) * 2 // 3])
    result = run_offline(bag, ScriptedPipeline(), progress=False)
    assert 50 < result.blocks < 100
    assert [c.condition for c in result.changes] == ["normal", "oil_whirl"]
    assert result.stopped is not None and "bag is damaged, reading stopped after" in result.stopped


def test_ros2_bag_record_bag_replays(tmp_path: Path) -> None:
    for storage in ("mcap", "sqlite3"):
        bag = ros2_record_bag(tmp_path / f"rosbag2_{storage}", storage)
        result = run_offline(bag, ScriptedPipeline(), progress=False)
        assert result.blocks == 60 and result.stopped is None
        assert [c.condition for c in result.changes] == ["normal", "oil_whirl"]


def test_progress_line_counts_the_blocks(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_blocks(tmp_path / "bag", 40)
    run_offline(bag, ScriptedPipeline(), progress=True)
    lines = capsys.readouterr().err.splitlines()      # not a terminal: a line per tenth
    assert lines[0].startswith("[") and " 1/40 blocks" in lines[0] and len(lines) <= 11
    assert " 40/40 blocks" in lines[-1] and "t=" in lines[-1]
    assert not any("reusing" in line for line in lines)


def run_replay(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rotor_diagnostics.tools.replay", *args],
                          capture_output=True, text=True, timeout=300, cwd=REPO,
                          env={**os.environ, "PYTHONPATH": str(REPO)})


def test_replay_cli_without_probe_data_is_one_line(tmp_path: Path) -> None:
    bag = tmp_path / "empty"
    with BagWriter(bag) as writer:
        writer.write_message("rotor/condition", 1, TYPESTORE.types["std_msgs/msg/String"](data="x"))
    out = run_replay(str(bag))
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "no probe data" in out.stderr
    missing = run_replay(str(tmp_path / "nope"))
    assert missing.returncode == 2 and missing.stderr.strip().endswith("no such bag "
                                                                       "(no directory, .mcap or .db3 file there).")


def test_replay_cli_damaged_bag(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                capsys: pytest.CaptureFixture[str]) -> None:
    bag = write_blocks(tmp_path / "bag", 150)
    data = storage_file(bag).read_bytes()
    storage_file(bag).write_bytes(data[: len(data) // 2])
    monkeypatch.setattr("rotor_diagnostics.tools.replay.make_pipeline", ScriptedPipeline)
    report = tmp_path / "timeline.json"
    code = replay_main(["replay", str(bag), "--report", str(report)])
    out, err = capsys.readouterr()
    assert code == 2
    assert "normal -> oil_whirl" in out
    assert err.count("\n") == 1 and err.startswith("replay: ") and "damaged" in err
    assert json.loads(report.read_text())["stopped"].endswith("the file was cut short")


# ------------------------------------------------------------------ replay, real pipeline


def whirl_bag(path: Path, storage: str = "mcap", seconds: float = 4.0) -> Path:
    """A synthetic 3000 r/min run with a 0.46X forward whirl at every plane."""
    from rotor_diagnostics.core.synthetic import Component, PlaneMotion, SyntheticRig
    motion = PlaneMotion((Component(order=1, forward_um=30.0),
                          Component(order=0.46, forward_um=40.0)))
    rig = SyntheticRig(planes={s: motion for s in ("bearing_a", "disk_b", "disk_c", "bearing_d")})
    with BagWriter(path, storage) as writer:
        for block in rig.blocks(seconds):
            writer.write_probe_block(block)
    return path


def test_replay_cli_reports_the_pipeline_timeline(tmp_path: Path) -> None:
    bag = whirl_bag(tmp_path / "whirl")
    report = tmp_path / "timeline.json"
    out = run_replay(str(bag), "--report", str(report))
    assert out.returncode == 0, out.stderr
    assert "Traceback" not in out.stderr
    assert "start -> normal" in out.stdout and "normal -> oil_whirl" in out.stdout
    assert "oil whirl [WARN]" in out.stdout
    saved = json.loads(report.read_text())
    assert [c["condition"] for c in saved["changes"]] == ["normal", "oil_whirl"]
    whirl = saved["changes"][1]
    assert 1.0 < whirl["time_s"] < 3.0
    assert {e["check"] for e in whirl["evidence"]} >= {"oil whirl"}
    assert all(e["values"] for e in whirl["evidence"])
    assert saved["stopped"] is None and saved["blocks"] == 200
    csv_report = tmp_path / "timeline.csv"
    assert run_replay(str(bag), "--report", str(csv_report), "--from", "1.0").returncode == 0
    rows = list(csv.DictReader(csv_report.open()))
    assert rows[0]["condition"] == "normal" and rows[-1]["condition"] == "oil_whirl"


def test_replay_cli_damaged_sqlite_bag_with_pipeline(tmp_path: Path) -> None:
    bag = whirl_bag(tmp_path / "whirl", "sqlite3")
    damage_sqlite(storage_file(bag), 0.75)  # rows from ~3 s on are lost
    out = run_replay(str(bag))
    assert out.returncode == 2
    assert "Traceback" not in out.stderr and out.stderr.count("\n") == 1
    assert "bag is damaged, reading stopped after" in out.stderr
    assert "normal -> oil_whirl" in out.stdout
    stopped_at = float(re.search(r"probe blocks up to sim time ([0-9.]+) s", out.stderr)[1])
    assert 2.5 < stopped_at < 3.3


def test_replay_cli_bad_report_name(tmp_path: Path) -> None:
    out = run_replay(str(tmp_path), "--report", str(tmp_path / "t.txt"))
    assert out.returncode == 2 and "use a .json or .csv file name" in out.stderr


# ------------------------------------------------------------------ replay --publish


def test_replay_publish_republishes_with_timing_and_clock(
        tmp_path: Path, node: Node, spawn_process: Callable[..., subprocess.Popen]) -> None:
    bag = tmp_path / "bag"
    with BagWriter(bag) as writer:
        for i in range(25):
            block = make_block(i, t0=10.0)
            writer.write_probe_block(block)
            writer.write_message("rotor/condition", sim_ns(block.time_s[-1]),
                                 TYPESTORE.types["std_msgs/msg/String"](data=f"c{i}"))
    got: list[tuple[float, str, object]] = []
    node.create_subscription(Float64MultiArray, "rotor/probes",
                             lambda m: got.append((time.monotonic(), "probe", m)),
                             qos_profile_sensor_data)
    node.create_subscription(String, "rotor/condition",
                             lambda m: got.append((time.monotonic(), "cond", m.data)),
                             QoSProfile(depth=50))
    node.create_subscription(Clock, "/clock", lambda m: got.append(
        (time.monotonic(), "clock", m.clock.sec + m.clock.nanosec * 1e-9)), QoSProfile(depth=50))
    proc = spawn_process(["-m", "rotor_diagnostics.tools.replay", str(bag), "--publish",
                          "--delay", "3.0"])
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    end = time.monotonic() + 30
    while proc.poll() is None and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    for _ in range(20):
        executor.spin_once(timeout_sec=0.05)
    executor.remove_node(node)
    assert proc.returncode == 0, proc.log_path.read_text()
    probes = [(t, m) for t, kind, m in got if kind == "probe"]
    conds = [m for _, kind, m in got if kind == "cond"]
    clocks = [m for _, kind, m in got if kind == "clock"]
    assert len(probes) == 25 and conds == [f"c{i}" for i in range(25)]
    assert clocks == pytest.approx([make_block(i, t0=10.0).time_s[-1] for i in range(25)])
    block = decode_probe_block(serialize_message(probes[7][1]))
    np.testing.assert_array_equal(block.displacement_um, make_block(7).displacement_um)
    span = probes[-1][0] - probes[0][0]
    assert 0.35 < span < 1.5  # 24 gaps of 20 ms as recorded


def test_replay_window_reads_fewer_blocks(tmp_path: Path) -> None:
    bag = write_blocks(tmp_path / "bag", 50)
    assert len(list(read_probe_blocks(bag, 0.5))) == 25
