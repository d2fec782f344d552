"""BagWriter output read by independent readers (rosbags AnyReader, mcap + mcap_ros2) and checked
against the rosbag2 Jazzy layout: profile, schemas with dependencies, channel QoS and type hash,
"rosbag2" metadata record, metadata.yaml version 9; the same calls give the same bytes."""
import hashlib

import numpy as np
import pytest
import yaml
from bag_samples import LATCHED, LOCK_STEP, RUN_METADATA, messages, topic_of, write_bag
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from bench_bag import format as fmt
from bench_bag.writer import BagWriter
from bench_bag.typestore import typestore
from bench_wire import messages as msg_defs

NAMES = msg_defs.message_names()


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bags") / "sample"
    items = messages(per_topic=3)
    write_bag(path, items, flush_every=7)
    return path, items


def _mcap(path):
    return path / f"{path.name}_0.mcap"


def _same(ours, theirs) -> None:
    """An rclpy message against a decoded object (mcap_ros2), field by field."""
    for field, kind in type(ours).get_fields_and_field_types().items():
        a, b = getattr(ours, field), getattr(theirs, field)
        if kind.startswith("sequence<") and "/" in kind:
            assert len(a) == len(b), field
            for x, y in zip(a, b):
                _same(x, y)
        elif "/" in kind:
            _same(a, b)
        elif kind.startswith("sequence<"):
            assert np.array_equal(np.asarray(a), np.asarray(b)), field
        else:
            assert a == b, field


def test_rosbags_anyreader_reads_every_topic_and_message(bag):
    from rosbags.highlevel import AnyReader

    path, items = bag
    store = typestore()
    with AnyReader([path], default_typestore=store) as reader:
        assert {c.topic for c in reader.connections} == {topic_of(n) for n in NAMES}
        got = [(c.topic, bytes(raw), t) for c, t, raw in reader.messages()]
        assert reader.message_count == len(items)
        for c in reader.connections:
            assert c.msgtype == next(i[1] for i in items if i[0] == c.topic)
        # decoded with the definitions stored in the bag, re-encoded: the written content
        for (topic, raw, t), (topic0, name, _msg, data, t0) in zip(got, items):
            assert (topic, raw, t) == (topic0, data, t0)
            decoded = reader.deserialize(raw, name)
            again = bytes(store.serialize_cdr(decoded, name))
            assert data[: len(again)] == again and not any(data[len(again):])


def test_mcap_ros2_decodes_every_message_equal_to_the_written_one(bag):
    path, items = bag
    with open(_mcap(path), "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        decoded = list(reader.iter_decoded_messages(log_time_order=True))
    assert len(decoded) == len(items)
    for (schema, channel, message, obj), (topic, name, msg, data, t) in zip(decoded, items):
        assert (channel.topic, schema.name, message.data, message.log_time) == (topic, name, data, t)
        assert message.publish_time == t + 7
        assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
        _same(msg, obj)


def test_metadata_yaml_counts_match_the_file(bag):
    path, items = bag
    doc = yaml.safe_load((path / "metadata.yaml").read_text())
    info = doc["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap" and info["ros_distro"] == "jazzy"
    assert info["relative_file_paths"] == [_mcap(path).name]
    assert info["message_count"] == len(items)
    assert info["starting_time"]["nanoseconds_since_epoch"] == items[0][4]
    assert info["duration"]["nanoseconds"] == items[-1][4] - items[0][4]
    (file,) = info["files"]
    assert file["path"] == _mcap(path).name and file["message_count"] == len(items)
    assert file["duration"] == info["duration"] and file["starting_time"] == info["starting_time"]
    assert info["custom_data"] == RUN_METADATA
    assert info["compression_format"] == "" and info["compression_mode"] == ""
    with open(_mcap(path), "rb") as f:
        summary = make_reader(f).get_summary()
    by_topic = {c.topic: summary.statistics.channel_message_counts.get(cid, 0)
                for cid, c in summary.channels.items()}
    for entry in info["topics_with_message_count"]:
        tm = entry["topic_metadata"]
        assert entry["message_count"] == by_topic[tm["name"]] == sum(1 for i in items if i[0] == tm["name"])
        assert tm["serialization_format"] == "cdr"
        assert tm["type_description_hash"] == msg_defs.generated_type_hash(tm["type"])
        assert tm["offered_qos_profiles"] == ([LATCHED] if tm["type"].endswith("BenchStatus") else [LOCK_STEP])


def test_schemas_hold_the_definition_with_its_dependencies(bag):
    path, _ = bag
    with open(_mcap(path), "rb") as f:
        schemas = {s.name: s for s in make_reader(f).get_summary().schemas.values()}
    assert set(schemas) == set(NAMES)
    text = schemas["bench_msgs/msg/CylinderState"].data.decode()
    blocks = text.split("\n" + "=" * 80 + "\n")
    assert [b.splitlines()[0] for b in blocks[1:]] == [
        "MSG: bench_msgs/BlockHeader", "MSG: builtin_interfaces/Time", "MSG: bench_msgs/ChamberState",
        "MSG: bench_msgs/Flow"]
    assert blocks[0] == fmt.msg_text("bench_msgs/msg/CylinderState")
    assert "int32 sec" in blocks[2] and "uint32 nanosec" in blocks[2]
    leaf = schemas["bench_msgs/msg/InjectionCommand"].data.decode()
    assert "=" * 80 not in leaf
    pump = schemas["bench_msgs/msg/PumpState"].data.decode()
    assert "MSG: bench_msgs/InjectionCommand" in pump  # a sequence of messages is a dependency too


def test_channel_metadata_has_qos_and_type_hash(bag):
    path, _ = bag
    with open(_mcap(path), "rb") as f:
        summary = make_reader(f).get_summary()
    for channel in summary.channels.values():
        name = summary.schemas[channel.schema_id].name
        assert channel.metadata["topic_type_hash"] == msg_defs.generated_type_hash(name)
        qos = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert qos == ([LATCHED] if name.endswith("BenchStatus") else [LOCK_STEP])
        assert qos[0]["history"] == "keep_last" and qos[0]["deadline"] == {"sec": 0, "nsec": 0}


def test_rosbag2_and_run_metadata_records(bag):
    path, items = bag
    with open(_mcap(path), "rb") as f:
        records = list(make_reader(f).iter_metadata())
    assert [r.name for r in records] == ["bench_run", "rosbag2", "rosbag2"]
    assert records[0].metadata == RUN_METADATA
    final = yaml.safe_load(records[-1].metadata["serialized_metadata"])
    assert final == yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert final["message_count"] == len(items)


def test_same_calls_give_the_same_bytes_whatever_the_flushes(tmp_path):
    items = messages(per_topic=4, seed=9)
    digests = set()
    for k, flush_every in enumerate([0, 0, 1, 5, 13]):
        write_bag(tmp_path / f"b{k}" / "run", items, flush_every=flush_every, chunk_size=4096)
        digests.add(hashlib.sha256(_mcap(tmp_path / f"b{k}" / "run").read_bytes()).hexdigest())
        assert (tmp_path / f"b{k}" / "run" / "metadata.yaml").read_text() == \
            (tmp_path / "b0" / "run" / "metadata.yaml").read_text()
    assert len(digests) == 1


def test_a_live_journal_holds_no_message_index_and_the_closed_bag_has_them(tmp_path):
    """A recorder's live file (periodic flushes) is written without message indexes, whose offsets the writer
    would otherwise keep in memory for every chunk until close; closing rewrites it with them, to the very
    bytes of the same calls written without flushes."""
    from mcap.exceptions import EndOfFile
    from mcap.records import Chunk, MessageIndex
    from mcap.stream_reader import StreamReader

    items = messages(per_topic=4, seed=3)
    plain = write_bag(tmp_path / "plain" / "run", items, chunk_size=4096, flush_period_s=None)
    w = BagWriter(tmp_path / "live" / "run", run_metadata=RUN_METADATA, chunk_size=4096, flush_period_s=1e9)
    for name in msg_defs.message_names():
        w.add_topic(topic_of(name), name, [LATCHED] if name.endswith("BenchStatus") else [LOCK_STEP],
                    msg_defs.generated_type_hash(name))
    for j, (topic, _name, _msg, data, t) in enumerate(items):
        w.write(topic, data, t, t + 7)
        if (j + 1) % 5 == 0:
            w.flush()
    kinds = set()
    with open(_mcap(tmp_path / "live" / "run"), "rb") as f:   # the journal as a kill would leave it: no footer
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=True).records:
                kinds.add(type(record))
        except EndOfFile:
            pass
    assert Chunk in kinds and MessageIndex not in kinds
    assert w.close() == plain
    with open(_mcap(tmp_path / "live" / "run"), "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.chunk_indexes and all(ci.message_index_offsets for ci in summary.chunk_indexes)
    assert _mcap(tmp_path / "live" / "run").read_bytes() == _mcap(tmp_path / "plain" / "run").read_bytes()


def test_qos_yaml_round_trips_and_infinite_durations():
    q = fmt.qos_dict("unknown", 0, "reliable", "transient_local", fmt.INFINITE_NS, fmt.INFINITE_NS,
                     "automatic", fmt.INFINITE_NS)
    assert q["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert fmt.parse_qos_yaml(fmt.qos_yaml([q, q])) == [q, q]
    assert fmt.duration_ns(q["lifespan"]) == fmt.INFINITE_NS


def test_writer_refuses_an_existing_bag_and_unknown_topics(tmp_path):
    write_bag(tmp_path / "b", messages(per_topic=1))
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / "b")
    w = BagWriter(tmp_path / "c")
    with pytest.raises(KeyError):
        w.write("/nope", b"\0\1\0\0", 1)
    w.close()
    info = yaml.safe_load((tmp_path / "c" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == 0 and info["topics_with_message_count"] == []


def test_file_passes_crc_validation_and_has_indexes(bag):
    from mcap.records import Footer
    from mcap.stream_reader import StreamReader

    path, items = bag
    with open(_mcap(path), "rb") as f:
        records = list(StreamReader(f, validate_crcs=True).records)
    assert isinstance(records[-1], Footer) and records[-1].summary_crc != 0
    with open(_mcap(path), "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.chunk_indexes and summary.statistics.message_count == len(items)
    assert summary.statistics.chunk_count == len(summary.chunk_indexes)
    assert all(ci.message_index_offsets for ci in summary.chunk_indexes)
    assert sorted(i.name for i in summary.metadata_indexes) == ["bench_run", "rosbag2", "rosbag2"]


def test_stored_schemas_alone_suffice_to_decode(bag):
    """rosbags with an empty type store: every type comes from the schemas in the bag."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    path, items = bag
    with AnyReader([path], default_typestore=get_typestore(Stores.EMPTY)) as reader:
        got = list(reader.messages())
        assert len(got) == len(items)
        for (c, _t, raw), (_topic, name, _m, data, _t0) in zip(got, items):
            assert c.msgtype == name
            again = bytes(reader.typestore.serialize_cdr(reader.deserialize(raw, name), name))
            assert data[: len(again)] == again and not any(data[len(again):])
