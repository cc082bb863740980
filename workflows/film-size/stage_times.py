"""The stage times the film-size and wall-speed workflows record: each stage appends 'start T'
and 'end T' (seconds since the epoch) to TARGET.time."""


def segments(path):
    """The (start, end) pairs of one TARGET.time file, or None where a stage started and has no
    recorded end (stopped before the Makefile recorded ends on a stop: its time is unknown).
    Lines are 'start T' or 'end T'; bare times (older files) alternate start and end."""
    pairs, begun, bare = [], None, 0
    for line in open(path).read().splitlines():
        words = line.split()
        if not words:
            continue
        if len(words) == 1:
            tag, value = ("start", "end")[bare % 2], words[0]
            bare += 1
        else:
            tag, value = words
        if tag == "start":
            if begun is not None:
                return None
            begun = float(value)
        elif begun is not None:
            pairs.append((begun, float(value)))
            begun = None
    return pairs if begun is None else None
