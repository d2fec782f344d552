"""Read a rosbag2-layout MCAP bag without ROS: topics (type, QoS, hash, count) and raw messages.

Used by the player and ``bench bag-info``; a bag whose writer was killed must first go through
``bench recover`` (it has no summary).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.reader import make_reader

from bench_bag import format as fmt


@dataclass
class TopicInfo:
    name: str
    type: str
    offered_qos_profiles: list = field(default_factory=list)
    type_hash: str = ""
    message_count: int = 0


def mcap_path(bag: Path | str) -> Path:
    """The storage file of a bag folder (or the file itself when given one)."""
    bag = Path(bag)
    if bag.is_file():
        return bag
    meta = bag / "metadata.yaml"
    if meta.is_file():
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
        return bag / info["relative_file_paths"][0]
    return bag / fmt.mcap_file_name(bag)


class BagReader:
    """``with BagReader(bag) as r: r.topics; for topic, data, log_ns, pub_ns in r.messages(): ...``"""

    def __init__(self, bag):
        self.path = mcap_path(bag)
        self._file = open(self.path, "rb")
        self._reader = make_reader(self._file)
        summary = self._reader.get_summary()
        if summary is None:
            self._file.close()
            raise ValueError(f"{self.path}: no summary (writer killed?): run `bench recover` first")
        self.summary = summary
        self.header = self._reader.get_header()
        counts = summary.statistics.channel_message_counts if summary.statistics else {}
        self.topics: dict[str, TopicInfo] = {}
        for cid, ch in sorted(summary.channels.items()):
            schema = summary.schemas.get(ch.schema_id)
            self.topics[ch.topic] = TopicInfo(
                ch.topic, schema.name if schema else "",
                fmt.parse_qos_yaml(ch.metadata.get("offered_qos_profiles", "")),
                ch.metadata.get("topic_type_hash", ""), counts.get(cid, 0))

    def metadata(self, name: str) -> list[dict]:
        """Every MCAP metadata record called ``name``, in file order."""
        return [m.metadata for m in self._reader.iter_metadata() if m.name == name]

    def messages(self, topics=None):
        """(topic, data, log_time_ns, publish_time_ns) in log-time order (file order among equal times)."""
        for _schema, channel, message in self._reader.iter_messages(topics=topics, log_time_order=True):
            yield channel.topic, message.data, message.log_time, message.publish_time

    def close(self):
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
