"""rosbag2 bags of the package's topics, written and read through rosbags (no rclpy here).

Format: rosbag2 metadata version 9 (what Jazzy's `ros2 bag record` writes), MCAP by default
or SQLite3, CDR payloads exactly as rmw serialises them (4-byte encapsulation header first).
Each message is stamped with a sim-time timestamp in ns, so `ros2 bag play` paces it by sim
time. QoS: every topic carries its offered QoS profiles (`offered_qos_profiles`), which rosbags
writes the way Jazzy's rosbag2 reads them: a YAML list with lower-case enum names
(`reliability: best_effort`, `history: keep_last`, ...) in metadata.yaml, the same list as a
YAML string in the MCAP channel metadata / SQLite3 `topics` table.

Topic names: bags hold fully-qualified names (`/rotor/probes`). Writers qualify a relative
name against a namespace (`record` uses its node's namespace, so `__ns:=/rig2` records
`/rig2/rotor/probes`). Readers accept both forms: an absolute name must match exactly; a
relative name matches `/<name>` or, failing that, the one recorded topic that ends in
`/<name>` (a namespaced recording); several such topics raise `AmbiguousTopic`.

Damage: a bag that rosbags cannot open (an MCAP cut short by a crash, with or without its
metadata.yaml; an SQLite3 file with corrupt pages) is read record by record as far as it is
intact, then `BagDamaged` says where reading stopped. Errors live in `bag_errors`.
"""

from __future__ import annotations

import logging
import re
import sqlite3
import struct
import sys
import zlib
from collections.abc import Iterable, Iterator, Sequence
from contextlib import suppress
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

import apsw
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Reader, ReaderError, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.metadata import parse_qos
from rosbags.typesys import Stores, get_typestore

from rotor_diagnostics.bags.errors import (
    AmbiguousTopic,
    BagDamaged,
    BagError,
    BagExists,
    BagNotFound,
    BagUnreadable,
    NoProbeData,
    ProbeLayoutError,
)
from rotor_diagnostics.core.stream import LayoutError, ProbeBlock, decode_message, encode

if sys.version_info >= (3, 14):
    from compression import zstd
else:
    from backports import zstd

log = logging.getLogger(__name__)

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
METADATA_VERSION = 9
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"
DIAGNOSTIC_ARRAY = "diagnostic_msgs/msg/DiagnosticArray"
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def _qos(reliability: QosReliability, depth: int) -> Qos:
    zero = QosTime(0, 0)  # 0 s = the rmw default: no deadline / lifespan / lease limit
    return Qos(QosHistory.KEEP_LAST, depth, reliability, QosDurability.VOLATILE, zero, zero,
               QosLiveliness.AUTOMATIC, zero, False)


SENSOR_DATA_QOS = _qos(QosReliability.BEST_EFFORT, 5)
RELIABLE_QOS = _qos(QosReliability.RELIABLE, 10)


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the package: name as in interfaces.md, message type, QoS it is offered with."""

    name: str
    msgtype: str
    qos: Qos


TOPICS: dict[str, TopicSpec] = {t.name: t for t in (
    TopicSpec("rotor/probes", FLOAT64_MULTI_ARRAY, SENSOR_DATA_QOS),
    TopicSpec("rotor/rig_state", DIAGNOSTIC_ARRAY, RELIABLE_QOS),
    TopicSpec("/diagnostics", DIAGNOSTIC_ARRAY, RELIABLE_QOS),
    TopicSpec("rotor/condition", "std_msgs/msg/String", RELIABLE_QOS),
    TopicSpec("rotor/spectrum", FLOAT64_MULTI_ARRAY, RELIABLE_QOS),
    TopicSpec("/clock", "rosgraph_msgs/msg/Clock", RELIABLE_QOS),
)}
PROBES_TOPIC = "rotor/probes"
CLOCK_TOPIC = "/clock"
RECORD_TOPICS: tuple[str, ...] = (
    "rotor/probes", "rotor/rig_state", "/diagnostics", "rotor/condition", "/clock")


def qualify(name: str, namespace: str = "/") -> str:
    """The fully-qualified form of a topic name: `rotor/probes` in `/rig2` is `/rig2/rotor/probes`."""
    if name.startswith("/"):
        return name
    return f"{namespace.rstrip('/')}/{name}"


def topic_spec(name: str) -> TopicSpec | None:
    """The table entry for a topic name, relative or fully qualified (in any namespace)."""
    if name in TOPICS:
        return TOPICS[name]
    for key, spec in TOPICS.items():
        if not key.startswith("/") and (name == f"/{key}" or name.endswith(f"/{key}")):
            return spec
    return None


def match_topic(name: str, recorded: Iterable[str], path: Path | str = "bag") -> str | None:
    """The recorded topic that `name` refers to (module docstring), or None.

    Raises:
        AmbiguousTopic: a relative name matches topics in several namespaces.
    """
    recorded = list(recorded)
    if name in recorded:
        return name
    if name.startswith("/"):
        return None
    if f"/{name}" in recorded:
        return f"/{name}"
    matches = sorted(t for t in recorded if t.endswith(f"/{name}"))
    if len(matches) > 1:
        raise AmbiguousTopic(path, name, matches)
    return matches[0] if matches else None


def sim_ns(seconds: float) -> int:
    """A sim time in s as a bag timestamp in ns (bag timestamps are unsigned)."""
    return max(0, int(round(seconds * 1e9)))


def probe_message(block: ProbeBlock) -> Any:
    """A rosbags `std_msgs/msg/Float64MultiArray` carrying one probe block."""
    label, n_channels, n_samples, data = encode(block)
    dim = TYPESTORE.types["std_msgs/msg/MultiArrayDimension"]
    layout = TYPESTORE.types["std_msgs/msg/MultiArrayLayout"](dim=[
        dim(label=label, size=n_channels, stride=n_channels * n_samples),
        dim(label="sample", size=n_samples, stride=n_samples)], data_offset=0)
    return TYPESTORE.types[FLOAT64_MULTI_ARRAY](layout=layout, data=data)


def decode_probe_block(data: bytes | memoryview) -> ProbeBlock:
    """Decode one serialised (CDR) `rotor/probes` message.

    Raises:
        LayoutError: not a probe block of the contract's layout.
        ValueError, struct.error, IndexError: the bytes are not a Float64MultiArray.
    """
    return decode_message(TYPESTORE.deserialize_cdr(bytes(data), FLOAT64_MULTI_ARRAY))


class BagWriter:
    """A new rosbag2 bag of CDR messages; use as a context manager.

    The bag is closed properly (index, metadata.yaml) on every exit of the `with` block,
    exceptions and KeyboardInterrupt included, so what was written stays readable.
    """

    def __init__(self, path: Path | str, storage: str = "mcap", *, namespace: str = "/") -> None:
        """Prepare a bag at `path` (a directory, created on open).

        Args:
            path: bag directory; must not exist.
            storage: "mcap" (default) or "sqlite3".
            namespace: namespace that relative topic names are qualified against.

        Raises:
            BagExists: `path` exists.
            BagError: unknown storage.
        """
        self.path = Path(path)
        if self.path.exists():
            raise BagExists(self.path)
        if storage not in STORAGES:
            raise BagError(f"unknown storage {storage!r}; use one of {', '.join(STORAGES)}.")
        self.storage = storage
        self.namespace = namespace
        self._writer = Writer(self.path, version=METADATA_VERSION, storage_plugin=STORAGES[storage])
        self._connections: dict[str, Connection] = {}
        self._open = False
        self.messages_written = 0
        self.bytes_written = 0

    def open(self) -> None:
        """Create the bag directory and storage file.

        Raises:
            BagExists: the path appeared meanwhile.
        """
        try:
            self._writer.open()
        except WriterError as exc:
            raise BagExists(self.path) from exc
        self._open = True

    def close(self) -> None:
        """Finish the storage file and write metadata.yaml (a no-op when not open)."""
        if not self._open:
            return
        self._open = False
        try:
            self._writer.close()
        except BaseException:
            with suppress(Exception):
                self._writer.abort()
            raise

    def __enter__(self) -> BagWriter:
        self.open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    @property
    def topics(self) -> list[str]:
        """Fully-qualified names of the topics added so far."""
        return list(self._connections)

    def add_topic(self, name: str, msgtype: str | None = None,
                  qos: Sequence[Qos] | None = None) -> str:
        """Add a topic; type and QoS default to the package's table (`TOPICS`).

        Args:
            name: topic name, qualified against the writer's namespace.
            msgtype: e.g. "std_msgs/msg/String"; needed for topics not in the table.
            qos: offered QoS profiles to record; default the table's profile.

        Returns:
            The fully-qualified topic name.

        Raises:
            BagError: bag not open, topic added twice, or unknown type.
        """
        if not self._open:
            raise BagError(f"{self.path}: bag is not open, cannot add topic {name!r}.")
        full = qualify(name, self.namespace)
        if full in self._connections:
            raise BagError(f"{self.path}: topic {full} was added already.")
        spec = topic_spec(full)
        msgtype = msgtype or (spec.msgtype if spec else None)
        if msgtype is None or msgtype not in TYPESTORE.types:
            raise BagError(f"{self.path}: cannot record {full}: message type {msgtype!r} "
                           "is not a ROS 2 Jazzy standard type.")
        if qos is None:
            qos = (spec.qos,) if spec and spec.msgtype == msgtype else (RELIABLE_QOS,)
        self._connections[full] = self._writer.add_connection(
            full, msgtype, typestore=TYPESTORE, offered_qos_profiles=list(qos))
        return full

    def write(self, topic: str, stamp_ns: int, data: bytes | memoryview) -> None:
        """Write one CDR-serialised message; a table topic not added yet is added.

        Raises:
            BagError: unknown topic, or bag not open.
        """
        full = qualify(topic, self.namespace)
        conn = self._connections.get(full)
        if conn is None:
            conn = self._connections[self.add_topic(full)]
        self._writer.write(conn, int(stamp_ns), data)
        self.messages_written += 1
        self.bytes_written += len(data)

    def write_message(self, topic: str, stamp_ns: int, msg: Any) -> None:
        """Serialise a rosbags message object (`TYPESTORE.types[...]`) and write it."""
        self.write(topic, stamp_ns, TYPESTORE.serialize_cdr(msg, msg.__msgtype__))

    def write_probe_block(self, block: ProbeBlock, stamp_ns: int | None = None,
                          topic: str = PROBES_TOPIC) -> None:
        """Write a probe block; stamped by default with its last sample's sim time."""
        stamp = sim_ns(float(block.time_s[-1])) if stamp_ns is None else stamp_ns
        self.write_message(topic, stamp, probe_message(block))

    def set_custom_data(self, key: str, value: str) -> None:
        """Store a key/value string in metadata.yaml's `custom_data`."""
        self._writer.set_custom_data(key, value)

    def flush(self) -> None:
        """Push what was written to the OS so that a crash loses little (best effort).

        SQLite3: commits the open transaction. MCAP: flushes completed chunks.
        """
        storage = getattr(self._writer, "storage", None)
        if (conn := getattr(storage, "conn", None)) is not None:
            conn.commit()
        if (bio := getattr(storage, "bio", None)) is not None:
            bio.flush()


# ----------------------------------------------------------------------------- reading


@dataclass(frozen=True)
class BagTopic:
    """A recorded topic: fully-qualified name, type, offered QoS, message count (None: unknown)."""

    name: str
    msgtype: str
    qos: tuple[Qos, ...]
    count: int | None


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: topic, type, bag timestamp (ns) and CDR bytes."""

    topic: str
    msgtype: str
    stamp_ns: int
    data: bytes

    def decode(self) -> Any:
        """The message as a rosbags object.

        Raises:
            BagError: the type is not a Jazzy standard type.
        """
        if self.msgtype not in TYPESTORE.types:
            raise BagError(f"cannot decode {self.topic}: unknown message type {self.msgtype!r}.")
        return TYPESTORE.deserialize_cdr(self.data, self.msgtype)


class _Damage(Exception):
    """Internal: a storage hit damage; the argument says what and where."""


class _Source(Protocol):
    def topics(self) -> dict[str, BagTopic]: ...
    def messages(self, names: set[str]) -> Iterator[tuple[str, int, bytes]]: ...
    def close(self) -> None: ...


_STORAGE_ERRORS = (ReaderError, apsw.Error, sqlite3.Error, OSError, EOFError, ValueError,
                   struct.error, RuntimeError, KeyError, IndexError, OverflowError,
                   zstd.ZstdError)


class _RosbagsSource:
    """An intact bag, directory or single storage file, read by rosbags."""

    def __init__(self, path: Path) -> None:
        self.reader = Reader(path)
        self.reader.open()

    def topics(self) -> dict[str, BagTopic]:
        out: dict[str, BagTopic] = {}
        for conn in self.reader.connections:
            qos = tuple(conn.ext.offered_qos_profiles) if isinstance(
                conn.ext, ConnectionExtRosbag2) else ()
            prev = out.get(conn.topic)
            count = conn.msgcount + (prev.count or 0 if prev else 0)
            out[conn.topic] = BagTopic(conn.topic, conn.msgtype, qos or (prev.qos if prev else ()),
                                       count)
        return out

    def messages(self, names: set[str]) -> Iterator[tuple[str, int, bytes]]:
        conns = [c for c in self.reader.connections if c.topic in names]
        if not conns:
            return
        it = self.reader.messages(connections=conns)
        while True:
            try:
                conn, stamp, data = next(it)
            except StopIteration:
                return
            except _STORAGE_ERRORS as exc:
                raise _Damage(f"{type(exc).__name__}: {exc}") from exc
            yield conn.topic, stamp, bytes(data)

    def close(self) -> None:
        self.reader.close()


def _parse_qos_text(text: str) -> tuple[Qos, ...]:
    try:
        return tuple(parse_qos(text))
    except Exception:  # noqa: BLE001 - a bad QoS string only loses the QoS, not the data
        return ()


class _Corrupt(Exception):
    """Internal: an MCAP record does not parse."""


class _Cursor:
    """Bounds-checked little-endian reads from one MCAP record body."""

    def __init__(self, buf: memoryview) -> None:
        self.buf, self.pos = buf, 0

    def take(self, n: int) -> memoryview:
        if n < 0 or self.pos + n > len(self.buf):
            raise _Corrupt(f"field of {n} bytes runs past its record")
        out = self.buf[self.pos:self.pos + n]
        self.pos += n
        return out

    def uint(self, size: int) -> int:
        return int.from_bytes(self.take(size), "little")

    def string(self) -> str:
        try:
            return bytes(self.take(self.uint(4))).decode()
        except UnicodeDecodeError as exc:
            raise _Corrupt("string is not UTF-8") from exc

    def map(self) -> dict[str, str]:
        sub = _Cursor(self.take(self.uint(4)))
        out: dict[str, str] = {}
        while sub.pos < len(sub.buf):
            key = sub.string()
            out[key] = sub.string()
        return out


MCAP_MAGIC = b"\x89MCAP0\r\n"


class _McapSalvage:
    """An MCAP file read record by record from its start, as far as it is intact.

    Needs neither the summary section nor metadata.yaml: schemas and channels come from the
    data section itself, as ros2 bag record and rosbags write them before the first message.
    """

    def __init__(self, path: Path, why: str) -> None:
        self.path, self.why = path, why
        with path.open("rb") as f:
            if f.read(8) != MCAP_MAGIC:
                raise BagUnreadable(path, f"not an MCAP file ({why})")
        log.info("%s: %s; reading its records one by one.", path, why)
        self.schemas: dict[int, str] = {}
        self.channels: dict[int, BagTopic] = {}
        self.damage: str | None = None
        self._scanned = False

    def topics(self) -> dict[str, BagTopic]:
        if not self._scanned:
            try:
                for _ in self._records(want=set()):
                    pass
            except _Damage as exc:
                self.damage = str(exc)
        return {t.name: t for t in self.channels.values()}

    def messages(self, names: set[str]) -> Iterator[tuple[str, int, bytes]]:
        yield from self._records(want=names)

    def close(self) -> None:
        pass

    def _records(self, want: set[str]) -> Iterator[tuple[str, int, bytes]]:
        with self.path.open("rb") as f:
            size = f.seek(0, 2)
            pos = f.seek(8)
            while True:
                if pos == size:
                    raise _Damage(f"file ends at byte {size} without the MCAP footer "
                                  "(the recording was not closed)")
                head = f.read(9)
                if len(head) < 9:
                    raise _Damage(f"file ends inside a record header at byte {pos}")
                op, length = head[0], int.from_bytes(head[1:], "little")
                if pos + 9 + length > size:
                    raise _Damage(f"record at byte {pos} runs past the end of the file "
                                  f"({size} bytes): the file was cut short")
                if op in (0x02, 0x0F):  # footer / data end: the data section is complete
                    break
                if op in (0x03, 0x04, 0x05, 0x06):
                    try:
                        yield from self._record(op, memoryview(f.read(length)), want, top=True)
                    except _Corrupt as exc:
                        raise _Damage(f"corrupt record at byte {pos} of the file: {exc}") from None
                else:
                    f.seek(length, 1)
                pos += 9 + length
        self._scanned = True

    def _walk(self, buf: memoryview, want: set[str]) -> Iterator[tuple[str, int, bytes]]:
        """The records inside one decompressed chunk."""
        pos, end = 0, len(buf)
        while pos < end:
            if pos + 9 > end:
                raise _Corrupt(f"chunk ends inside a record header at byte {pos}")
            op = buf[pos]
            length = int.from_bytes(buf[pos + 1:pos + 9], "little")
            if pos + 9 + length > end:
                raise _Corrupt(f"record at byte {pos} of the chunk runs past its end ({end} bytes)")
            yield from self._record(op, buf[pos + 9:pos + 9 + length], want, top=False)
            pos += 9 + length

    def _record(self, op: int, body: memoryview, want: set[str],
                top: bool) -> Iterator[tuple[str, int, bytes]]:
        cur = _Cursor(body)
        if op == 0x03:
            sid = cur.uint(2)
            self.schemas[sid] = cur.string()
        elif op == 0x04:
            cid, sid = cur.uint(2), cur.uint(2)
            topic, _encoding, meta = cur.string(), cur.string(), cur.map()
            qos = _parse_qos_text(meta.get("offered_qos_profiles", ""))
            self.channels[cid] = BagTopic(topic, self.schemas.get(sid, ""), qos, None)
        elif op == 0x05:
            cid, _seq, stamp = cur.uint(2), cur.uint(4), cur.uint(8)
            cur.uint(8)
            channel = self.channels.get(cid)
            if channel is None:
                raise _Corrupt(f"message on unknown channel {cid}")
            if channel.name in want:
                yield channel.name, stamp, bytes(body[cur.pos:])
        elif op == 0x06 and top:
            cur.uint(8), cur.uint(8)
            size, crc = cur.uint(8), cur.uint(4)
            compression = cur.string()
            raw = self._decompress(bytes(cur.take(cur.uint(8))), compression, size)
            if crc and zlib.crc32(raw) != crc:
                raise _Corrupt("chunk checksum mismatch")
            yield from self._walk(memoryview(raw), want)

    @staticmethod
    def _decompress(data: bytes, compression: str, size: int) -> bytes:
        try:
            if compression == "zstd":
                raw = zstd.decompress(data)
            elif compression == "lz4":
                import lz4.frame
                raw = lz4.frame.decompress(data)
            elif compression == "":
                raw = data
            else:
                raise _Corrupt(f"unknown chunk compression {compression!r}")
        except (zstd.ZstdError, RuntimeError, ValueError) as exc:
            raise _Corrupt(f"chunk does not decompress ({exc})") from exc
        if len(raw) != size:
            raise _Corrupt(f"chunk holds {len(raw)} bytes, its header says {size}")
        return raw


class _SqliteSalvage:
    """An SQLite3 storage file read row by row in insertion order, up to its first bad page."""

    def __init__(self, path: Path, why: str) -> None:
        self.path = path
        try:
            self.db = sqlite3.connect(f"file:{path}?mode=ro&immutable=1", uri=True)
            cols = {row[1] for row in self.db.execute("PRAGMA table_info(topics)")}
            qos_col = "offered_qos_profiles" if "offered_qos_profiles" in cols else "''"
            rows = self.db.execute(f"SELECT id, name, type, {qos_col} FROM topics").fetchall()
        except sqlite3.Error as exc:
            raise BagUnreadable(path, f"{exc} (rosbags: {why})") from exc
        self._topics = {tid: BagTopic(name, mtype, _parse_qos_text(qos or ""), None)
                        for tid, name, mtype, qos in rows}
        log.info("%s: %s; reading its rows one by one.", path, why)

    def topics(self) -> dict[str, BagTopic]:
        return {t.name: t for t in self._topics.values()}

    def messages(self, names: set[str]) -> Iterator[tuple[str, int, bytes]]:
        last_id = None
        try:
            rows = self.db.execute("SELECT id, topic_id, timestamp, data FROM messages ORDER BY id")
            for row_id, tid, stamp, data in rows:
                topic = self._topics.get(tid)
                if topic is None:
                    raise _Damage(f"row {row_id} refers to unknown topic id {tid}")
                last_id = row_id
                if topic.name in names:
                    yield topic.name, int(stamp), bytes(data)
        except sqlite3.Error as exc:
            after = "before the first row" if last_id is None else f"after row {last_id}"
            raise _Damage(f"database error {after}: {exc}") from exc

    def close(self) -> None:
        self.db.close()


def _natural_key(path: Path) -> list[object]:
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", path.name)]


def _open_file(path: Path) -> _Source:
    try:
        return _RosbagsSource(path)
    except _STORAGE_ERRORS as exc:
        why = f"{type(exc).__name__}: {exc}"
    if path.suffix == ".mcap":
        return _McapSalvage(path, why)
    if path.suffix == ".db3":
        return _SqliteSalvage(path, why)
    raise BagUnreadable(path, why)


def _open_sources(path: Path) -> list[_Source]:
    if not path.exists():
        raise BagNotFound(path)
    if path.is_file():
        return [_open_file(path)]
    files = sorted((p for p in path.iterdir() if p.suffix in (".mcap", ".db3")), key=_natural_key)
    why = "no metadata.yaml and no .mcap or .db3 file in it"
    if (path / "metadata.yaml").exists():
        try:
            return [_RosbagsSource(path)]
        except (*_STORAGE_ERRORS, FileNotFoundError) as exc:
            why = f"{type(exc).__name__}: {exc}"
    if not files:
        raise BagUnreadable(path, why)
    return [_open_file(p) for p in files]


class BagReader:
    """A bag written by this package or by `ros2 bag record` (MCAP or SQLite3, directory or
    single storage file), damaged or not; use as a context manager.

    `messages()` and `probe_blocks()` deliver what is intact, then raise `BagDamaged` if
    reading stopped at damage. `messages_read` / `last_stamp_ns` say how far they got.
    """

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self._sources: list[_Source] = []
        self._topics: dict[str, BagTopic] | None = None
        self.messages_read = 0
        self.last_stamp_ns: int | None = None

    def open(self) -> None:
        """Open the bag.

        Raises:
            BagNotFound, BagUnreadable: nothing readable at the path.
        """
        self._sources = _open_sources(self.path)

    def close(self) -> None:
        """Close the storage files."""
        sources, self._sources = self._sources, []
        for src in sources:
            with suppress(Exception):
                src.close()

    def __enter__(self) -> BagReader:
        self.open()
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    @property
    def topics(self) -> dict[str, BagTopic]:
        """Recorded topics by fully-qualified name."""
        if self._topics is None:
            merged: dict[str, BagTopic] = {}
            for src in self._sources:
                for name, topic in src.topics().items():
                    prev = merged.get(name)
                    if prev is not None:
                        count = None if prev.count is None or topic.count is None \
                            else prev.count + topic.count
                        topic = BagTopic(name, prev.msgtype, prev.qos or topic.qos, count)
                    merged[name] = topic
            self._topics = merged
        return self._topics

    @property
    def damage(self) -> str | None:
        """What damage opening the bag found already (None: none found yet)."""
        _ = self.topics
        return next((d for s in self._sources if (d := getattr(s, "damage", None))), None)

    def resolve(self, name: str) -> str | None:
        """The recorded topic a (relative or absolute) name refers to, or None."""
        return match_topic(name, self.topics, self.path)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Messages of the given topics (default all), in storage order.

        Raises:
            BagDamaged: after the last intact message, when the bag is damaged.
            AmbiguousTopic: a relative name matches several namespaces.
        """
        if topics is None:
            names = set(self.topics)
        else:
            names = {r for t in topics if (r := self.resolve(t)) is not None}
        types = {name: self.topics[name].msgtype for name in names}
        self.messages_read, self.last_stamp_ns = 0, None
        for src in self._sources:
            try:
                for topic, stamp, data in src.messages(names):
                    self.messages_read += 1
                    self.last_stamp_ns = stamp
                    yield BagMessage(topic, types.get(topic, ""), stamp, data)
            except _Damage as exc:
                raise BagDamaged(self.path, str(exc), self.messages_read,
                                 self.last_stamp_ns) from None

    def probe_blocks(self, start_s: float | None = None, end_s: float | None = None,
                     topic: str = PROBES_TOPIC) -> Iterator[ProbeBlock]:
        """Probe blocks overlapping sim time [start_s, end_s), in storage order.

        Raises:
            NoProbeData: no probe topic, or no block in the window.
            ProbeLayoutError: the first probe message has a layout this package does not
                understand (later ones that do not are skipped with a warning).
            BagDamaged: after the last intact block, when the bag is damaged.
        """
        name = self.resolve(topic)
        if name is None and (damage := self.damage) is not None:
            raise BagDamaged(self.path, damage, 0, None, 0, None)
        if name is None:
            listed = ", ".join(sorted(self.topics)) or "none"
            raise NoProbeData(f"{self.path}: no probe data: no {topic} topic "
                              f"(recorded topics: {listed}).")
        if self.topics[name].msgtype != FLOAT64_MULTI_ARRAY:
            raise ProbeLayoutError(f"{self.path}: {name} is {self.topics[name].msgtype}, "
                                   f"not {FLOAT64_MULTI_ARRAY}.")
        yielded, decoded, skipped = 0, 0, 0
        last_sim: float | None = None
        try:
            for msg in self.messages([name]):
                try:
                    block = decode_probe_block(msg.data)
                except LayoutError as exc:
                    if decoded == 0:
                        raise ProbeLayoutError(f"{self.path}: probe messages on {name} have a "
                                               f"layout this package does not know: {exc}") from exc
                    skipped += 1
                    continue
                except (ValueError, struct.error, IndexError) as exc:
                    raise BagDamaged(self.path, f"message {self.messages_read} on {name} does "
                                     f"not deserialise ({exc})", self.messages_read - 1,
                                     self.last_stamp_ns) from None
                decoded += 1
                t0, t1 = float(block.time_s[0]), float(block.time_s[-1])
                if (start_s is not None and t1 < start_s) or (end_s is not None and t0 >= end_s):
                    continue
                yielded += 1
                last_sim = t1
                yield block
        except BagDamaged as exc:
            raise exc.with_blocks(yielded, last_sim) from None
        finally:
            if skipped:
                log.warning("%s: skipped %d probe messages with an unknown layout.",
                            self.path, skipped)
        if yielded == 0:
            window = "" if start_s is None and end_s is None else \
                f" between sim time {start_s if start_s is not None else '-inf'} s and " \
                f"{end_s if end_s is not None else 'inf'} s"
            raise NoProbeData(f"{self.path}: no probe data: no probe block on {name}{window}.")


def read_messages(path: Path | str, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
    """Iterate the messages of a bag (see `BagReader.messages`)."""
    with BagReader(path) as reader:
        yield from reader.messages(topics)


def read_probe_blocks(path: Path | str, start_s: float | None = None,
                      end_s: float | None = None, *, topic: str = PROBES_TOPIC,
                      ) -> Iterator[ProbeBlock]:
    """Iterate the probe blocks of a bag (see `BagReader.probe_blocks`)."""
    with BagReader(path) as reader:
        yield from reader.probe_blocks(start_s, end_s, topic)
