#!/usr/bin/env python3
"""Fails if a quoted #include crosses the layering: engine/model and analysis may include only
engine/model headers (and their own); engine may not include analysis or apps headers."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
inc = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
own = {d: {p.name for p in (root / d).glob("*.hpp")} for d in ("engine", "analysis", "apps")}
model = {p.name for p in (root / "engine" / "model").glob("*.hpp")}
bad = []


def check(path, allowed):
    for n, line in enumerate(path.read_text().splitlines(), 1):
        m = inc.match(line)
        if m and not allowed(m.group(1)):
            bad.append(f"{path.relative_to(root)}:{n}: includes \"{m.group(1)}\"")


def in_model(h):
    return h.startswith("model/") and h[len("model/"):] in model


for f in (root / "engine" / "model").glob("*.hpp"):
    check(f, lambda h: h in model)
for f in list((root / "analysis").glob("*.[ch]pp")):
    check(f, lambda h: in_model(h) or h in own["analysis"])
for f in list((root / "engine").glob("*.[ch]pp")):
    check(f, lambda h: in_model(h) or (h in own["engine"] and h not in own["analysis"]
                                        and h not in own["apps"]))
if bad:
    print("layering violated (apps -> analysis -> engine/model <- engine):")
    print("\n".join(bad))
    sys.exit(1)
print("layering holds")
