"""Bag size per topic (issue 12, target 2): for each topic of a recorded bag, its messages, the CDR bytes and
the zstd-compressed bytes per simulated second, and the whole file's MB per simulated second.

    .venv/bin/python benchmarks/bench_bag_size.py BAG [BAG ...]

A topic's compressed figure is its own message stream compressed alone, in pieces of the writer's chunk size at
the writer's zstd level (the file compresses the topics interleaved, so the figures sum to about, not exactly,
the file's size). Prints figures; asserts nothing.
"""
from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import zstandard
from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench_bag.writer import DEFAULT_CHUNK_SIZE  # noqa: E402


def sim_seconds(bag: Path) -> float:
    """The bag's duration [s] from metadata.yaml (sim time under `bench up`)."""
    import yaml

    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return meta["duration"]["nanoseconds"] * 1e-9


def _compressed(payloads: list[bytes], chunk_size: int) -> int:
    total, piece = 0, bytearray()
    for p in payloads:
        piece += p
        if len(piece) >= chunk_size:
            total += len(zstandard.compress(bytes(piece)))
            piece = bytearray()
    return total + (len(zstandard.compress(bytes(piece))) if piece else 0)


def measure(bag: Path, chunk_size: int = DEFAULT_CHUNK_SIZE) -> dict:
    """{sim_s, file_mb_per_s, topics: {topic: {messages, raw_mb_per_s, zstd_mb_per_s}}} of one bag."""
    payloads: dict[str, list[bytes]] = defaultdict(list)
    files = sorted(Path(bag).glob("*.mcap"))
    for f in files:
        with open(f, "rb") as fh:
            for _, channel, message in make_reader(fh).iter_messages(log_time_order=True):
                payloads[channel.topic].append(message.data)
    sim_s = sim_seconds(Path(bag))
    topics = {t: {"messages": len(p), "raw_mb_per_s": sum(map(len, p)) / 1e6 / sim_s,
                  "zstd_mb_per_s": _compressed(p, chunk_size) / 1e6 / sim_s} for t, p in sorted(payloads.items())}
    return {"sim_s": sim_s, "file_mb_per_s": sum(f.stat().st_size for f in files) / 1e6 / sim_s, "topics": topics}


def print_table(bag: Path, m: dict, file=sys.stdout) -> None:
    rows = sorted(m["topics"].items(), key=lambda kv: -kv[1]["raw_mb_per_s"])
    raw = sum(r["raw_mb_per_s"] for _, r in rows)
    print(f"\n{bag}: {m['sim_s']:.3f} s simulated, file {m['file_mb_per_s']:.2f} MB per simulated second", file=file)
    print(f"{'topic':28s} {'msgs':>7s} {'raw MB/s':>9s} {'share':>6s} {'zstd MB/s':>10s}", file=file)
    for t, r in rows:
        print(f"{t:28s} {r['messages']:7d} {r['raw_mb_per_s']:9.3f} {100 * r['raw_mb_per_s'] / raw:5.1f}% "
              f"{r['zstd_mb_per_s']:10.3f}", file=file)
    print(f"{'sum':28s} {'':7s} {raw:9.3f} {'':6s} {sum(r['zstd_mb_per_s'] for _, r in rows):10.3f}", file=file)


def main(argv: list[str] | None = None) -> None:
    for bag in map(Path, argv if argv is not None else sys.argv[1:]):
        print_table(bag, measure(bag))


if __name__ == "__main__":
    main()
