"""Read a wbc MCAP log back: its channels, message counts and the CoM over time.

Run: ``python examples/read_log.py OUT/stability-on/log.mcap`` (needs the
``mcap`` package, part of ``pip install '.[sim]'``).
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

from mcap.reader import make_reader


def main(path: Path) -> Counter:
    """Print the log's topics with their message counts and CoM extremes; return the counts."""
    counts: Counter = Counter()
    com_x: list[float] = []
    with path.open("rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            counts[f"{channel.topic} ({schema.name if schema else 'no schema'})"] += 1
            if channel.topic == "/com":
                com_x.append(json.loads(message.data)["actual"]["x"])
    for topic, n in sorted(counts.items()):
        print(f"{n:6d}  {topic}")
    if com_x:
        print(f"CoM x: {min(com_x) * 1e3:.1f} to {max(com_x) * 1e3:.1f} mm (right sole frame)")
    return counts


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python examples/read_log.py LOG.mcap")
    main(Path(sys.argv[1]))
