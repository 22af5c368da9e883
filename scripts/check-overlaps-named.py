#!/usr/bin/env python3
"""Every overlapping pair part-overlaps finds is named by a warning of the build.

Usage: check-overlaps-named.py DIAGNOSTICS.jsonl PART-OVERLAPS-OUTPUT.txt

DIAGNOSTICS.jsonl is `faultline build ... --message-format json` (one JSON
object per line); the second file is what scripts/part-overlaps printed for
the build's glb with `--max` large enough to list every defect. A pair is
named when one diagnostic's message, notes or labels quote both parts
(`name`). Exits 1 and lists the pairs no warning names; exits 1 too when
the output lacks part-overlaps' summary line, or its count of pairs disagrees
with the pairs listed (the tool did not read the glb: 0 pairs would pass
vacuously). Meant for random
(inconsistent) generated networks, where faultline must warn of what an
independent boolean finds (issue 12).
"""
import json
import re
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    texts = []
    with open(sys.argv[1], encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line.startswith("{"):
                continue
            d = json.loads(line)
            parts = [d.get("message") or ""] + list(d.get("notes") or [])
            parts += [l.get("message") or "" for l in d.get("labels") or []]
            texts.append(" ".join(parts))
    pairs = []
    summary = None
    pattern = re.compile(r"^overlap: (\S+) and (\S+): ")
    counted = re.compile(r"^\d+ solid parts, \d+ surfaces; \d+ not closed; (\d+) overlapping pairs ")
    with open(sys.argv[2], encoding="utf-8") as f:
        for line in f:
            m = pattern.match(line)
            if m:
                pairs.append((m.group(1), m.group(2)))
            elif line.startswith("... and "):
                sys.exit("part-overlaps output is truncated: run it with a larger --max")
            elif counted.match(line):
                summary = int(counted.match(line).group(1))
    if summary is None:
        sys.exit("part-overlaps output has no summary line: the tool did not read the glb")
    if summary != len(pairs):
        sys.exit(f"part-overlaps counts {summary} overlapping pairs but lists {len(pairs)}")
    missing = [
        (a, b)
        for a, b in pairs
        if not any(f"`{a}`" in t and f"`{b}`" in t for t in texts)
    ]
    for a, b in missing:
        print(f"not named by any warning: {a} and {b}")
    print(f"{len(pairs)} overlapping pairs, {len(pairs) - len(missing)} named by a warning")
    sys.exit(1 if missing else 0)


if __name__ == "__main__":
    main()
