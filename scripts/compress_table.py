#!/usr/bin/env python3
"""Markdown rows of the compression table in docs/colour.md from `eells compress --report` JSON.

Usage: python3 scripts/compress_table.py REPORT.json ...

Each REPORT.json is the stdout of one `eells compress --report` run. One row per file: RGB RMSE of
every method, container / PNG / JPEG-90 bytes, seconds per method and the Newton iterations (with
the stop reason where it is not `tolerance`) of the two S¹ methods.
"""
import json
import os
import sys

ORDER = ["real", "cossin", "s1", "s1-edges"]


def row(path):
    with open(path) as f:
        r = json.load(f)
    name = os.path.basename(r["image"]).split(".")[0].split("_")[0]
    m = {x["method"]: x for x in r["methods"]}

    def its(k):
        x = m[k]
        s = str(x["iterations"])
        return s if x["stop"] == "tolerance" else f"{s} {x['stop']}"

    b = r["bytes"]
    cells = [
        name,
        f"{r['width']}×{r['height']}",
        str(r["samples"]),
        *[f"{m[k]['rmse']:.4f}" for k in ORDER],
        str(b["container"]),
        str(b["input_file"]),
        str(b["jpeg_q90"]),
        " / ".join(f"{m[k]['seconds']:.1f}" for k in ORDER) + f" ({its('s1')}, {its('s1-edges')})",
    ]
    return "| " + " | ".join(cells) + " |"


if __name__ == "__main__":
    for p in sys.argv[1:]:
        print(row(p))
