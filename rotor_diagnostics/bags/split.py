"""A rosbag2 MCAP bag split into several files, as `ros2 bag record --max-bag-size/-duration`.

The bag stays one directory: `<name>_0.mcap`, `<name>_1.mcap`, … and one metadata.yaml that
lists them all (`relative_file_paths`, `files`), which `ros2 bag play` and rosbags' Reader
read as one bag. A new file starts before the message that would take the current one past
`max_bytes` of message data or a span of `max_duration_ns` of timestamps (0: no limit of
that kind).

Why split: an MCAP writer keeps the index of every chunk it wrote (about 0.25 kB per MiB of
messages) until the file is closed, so the memory of a recording that never splits grows with
it. Each file here is written by its own rosbags `Writer`; its index is freed when it closes.

A file is written at its final place, with an empty directory `<name>_<i>/` beside it (rosbags
writes that file's own metadata.yaml there when it closes; it is read and removed). After a
crash the bag holds complete files and one cut short, and no metadata.yaml: `BagReader`
reads them in order and salvages the last.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rosbags.interfaces import Connection, Qos
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys.store import Typestore
from ruamel.yaml import YAML

_INFO = "rosbag2_bagfile_information"
_NO_MESSAGES_NS = 2**63 - 1


@dataclass
class _Topic:
    name: str
    msgtype: str
    typestore: Typestore
    qos: list[Qos]


@dataclass
class _Part:
    writer: Writer
    connections: dict[str, Connection] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None
    bytes: int = 0


class SplitWriter:
    """The part of rosbags' `Writer` interface `BagWriter` uses, over a series of files."""

    def __init__(self, path: Path, version: int, max_bytes: int = 0,
                 max_duration_ns: int = 0) -> None:
        self.path = path
        self.version = version
        self.max_bytes = max_bytes
        self.max_duration_ns = max_duration_ns
        self.custom_data: dict[str, str] = {}
        self._topics: list[_Topic] = []
        self._part: _Part | None = None
        self._files: list[dict[str, Any]] = []
        self._counts: dict[str, dict[str, Any]] = {}

    @property
    def storage(self) -> Any:
        """The storage of the file being written (for `BagWriter.flush`)."""
        return self._part.writer.storage if self._part else None

    def open(self) -> None:
        """Create the bag directory and its first file.

        Raises:
            WriterError: the directory exists.
        """
        try:
            self.path.mkdir(mode=0o755, parents=True)
        except FileExistsError:
            raise WriterError(f"{self.path} exists already, not overwriting.") from None
        self._start_part()

    def add_connection(self, topic: str, msgtype: str, *, typestore: Typestore,
                       offered_qos_profiles: list[Qos]) -> Connection:
        """Add a topic to this file and to every later one."""
        self._topics.append(_Topic(topic, msgtype, typestore, offered_qos_profiles))
        return self._connect(self._topics[-1])

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        """Write a message, to a new file first if it would take this one past a limit."""
        part = self._part
        assert part is not None
        if part.start_ns is not None and self._full(part, timestamp, len(data)):
            self._close_part()
            part = self._start_part()
        part.start_ns = timestamp if part.start_ns is None else min(part.start_ns, timestamp)
        part.end_ns = timestamp if part.end_ns is None else max(part.end_ns, timestamp)
        part.bytes += len(data)
        part.writer.write(part.connections[connection.topic], timestamp, data)

    def set_custom_data(self, key: str, value: str) -> None:
        """Store a key/value string in metadata.yaml's `custom_data`."""
        self.custom_data[key] = value

    def close(self) -> None:
        """Close the last file and write the bag's metadata.yaml listing every file."""
        info = self._close_part()
        info["relative_file_paths"] = [f["path"] for f in self._files]
        info["files"] = self._files
        info["message_count"] = sum(f["message_count"] for f in self._files)
        starts = [f["starting_time"]["nanoseconds_since_epoch"] for f in self._files
                  if f["message_count"]]
        ends = [f["starting_time"]["nanoseconds_since_epoch"] + f["duration"]["nanoseconds"]
                for f in self._files if f["message_count"]]
        start = min(starts, default=_NO_MESSAGES_NS)
        info["starting_time"] = {"nanoseconds_since_epoch": start}
        info["duration"] = {"nanoseconds": max(ends) - start if ends else 0}
        info["topics_with_message_count"] = list(self._counts.values())
        info["custom_data"] = self.custom_data or None
        yaml = YAML(typ="safe")
        yaml.default_flow_style = False
        tmp = self.path / "metadata.yaml.tmp"
        with tmp.open("w", encoding="utf8") as out:
            yaml.dump({_INFO: info}, out)
        tmp.replace(self.path / "metadata.yaml")

    def abort(self) -> None:
        """Close the file being written without its index."""
        part, self._part = self._part, None
        if part is not None:
            part.writer.abort()

    def _full(self, part: _Part, timestamp: int, size: int) -> bool:
        """Whether the message would take the file past a limit. The duration is the span
        of the file's stamps, so a clock that starts again (a restarted simulator's sim
        time) starts a new file instead of stretching this one."""
        assert part.start_ns is not None and part.end_ns is not None
        span = max(part.end_ns, timestamp) - min(part.start_ns, timestamp)
        return 0 < self.max_bytes < part.bytes + size or 0 < self.max_duration_ns <= span

    def _connect(self, topic: _Topic) -> Connection:
        assert self._part is not None
        connection = self._part.writer.add_connection(
            topic.name, topic.msgtype, typestore=topic.typestore,
            offered_qos_profiles=topic.qos)
        self._part.connections[topic.name] = connection
        return connection

    def _start_part(self) -> _Part:
        """Open file `<name>_<i>.mcap` (rosbags names it after its directory, moved up)."""
        stage = self.path / f"{self.path.name}_{len(self._files)}"
        writer = Writer(stage, version=self.version, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        live = writer.storage.path
        live.rename(self.path / live.name)  # the open file follows; rosbags only writes to it
        writer.storage.path = self.path / live.name
        self._part = _Part(writer)
        for topic in self._topics:
            self._connect(topic)
        return self._part

    def _close_part(self) -> dict[str, Any]:
        """Close the file being written; its metadata (rosbags' own, read back)."""
        part, self._part = self._part, None
        assert part is not None
        part.writer.close()
        stage = part.writer.path
        info = YAML(typ="safe").load((stage / "metadata.yaml").read_text("utf8"))[_INFO]
        shutil.rmtree(stage)
        self._files.append(info["files"][0])
        for entry in info["topics_with_message_count"]:
            name = entry["topic_metadata"]["name"]
            known = self._counts.setdefault(name, dict(entry, message_count=0))
            known["message_count"] += entry["message_count"]
        return info
