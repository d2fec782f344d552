"""``bench bag-info BAG``: a summary of a bag, laid out like ``ros2 bag info``."""
from __future__ import annotations

HELP = "print a summary of a bag (files, duration, topics with counts, run metadata)"
READS_FILES = True   # a truncated or garbage input: one line of error, exit 2 (bench.cli)


def add_arguments(p) -> None:
    p.add_argument("bag", metavar="BAG", help="bag folder (rosbag2 layout)")


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024
    return ""


def _stamp(ns: int) -> str:
    import datetime

    t = datetime.datetime.fromtimestamp(ns // 1_000_000_000, tz=datetime.timezone.utc)
    return f"{t:%b %e %Y %H:%M:%S}.{ns % 1_000_000_000:09d} ({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})"


def run(args) -> int:
    from pathlib import Path

    import yaml

    from bench_bag import format as fmt
    from bench_bag.reader import BagReader
    from bench_bag.writer import RUN_METADATA_NAME
    from sim_core.config import ConfigError

    bag = Path(args.bag)
    if not bag.exists():
        raise ConfigError(f"bag not found: {bag}")
    try:
        reader = BagReader(bag)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    with reader:
        stats = reader.summary.statistics
        meta_path = bag / "metadata.yaml" if bag.is_dir() else None
        info = None
        if meta_path and meta_path.is_file():
            info = yaml.safe_load(meta_path.read_text())["rosbag2_bagfile_information"]
        run_meta = (reader.metadata(RUN_METADATA_NAME) or [{}])[-1]
        start, end = stats.message_start_time, stats.message_end_time
        width = max([len(t) for t in reader.topics] + [1])
        lines = [
            f"Files:             {reader.path.name}",
            f"Bag size:          {_size(reader.path.stat().st_size)}",
            f"Storage id:        {fmt.STORAGE_ID}",
            f"ROS Distro:        {(info or {}).get('ros_distro', '?')}",
            f"Duration:          {(end - start) / 1e9:.9f}s",
            f"Start:             {_stamp(start)}",
            f"End:               {_stamp(end)}",
            f"Messages:          {stats.message_count}",
        ]
        for i, (name, t) in enumerate(reader.topics.items()):
            head = "Topic information: " if i == 0 else " " * 19
            lines.append(f"{head}Topic: {name:<{width}} | Type: {t.type} | Count: {t.message_count} | "
                         f"Serialization Format: {fmt.MESSAGE_ENCODING}")
        if not reader.topics:
            lines.append("Topic information:")
        lines.append("Services:          0")
        for i, (k, v) in enumerate(run_meta.items()):
            lines.append(f"{'Run metadata:      ' if i == 0 else ' ' * 19}{k}: {v}")
        print("\n".join(lines))
        if info is None:
            print("warning: no metadata.yaml (run `bench recover` on a killed recording)")
        elif info.get("message_count") != stats.message_count:
            print(f"warning: metadata.yaml says {info.get('message_count')} messages, the file holds "
                  f"{stats.message_count} (run `bench recover`)")
    return 0
