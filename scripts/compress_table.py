#!/usr/bin/env python3
"""Markdown rows of the compression tables in docs/colour.md from `eells compress --report` JSON.

Usage: python3 scripts/compress_table.py REPORT.json ...

Each REPORT.json is the stdout of one `eells compress --report` run. Prints two tables:
1. RGB RMSE of every method (the best of a row in bold), the floor set by 8-bit S and V
   (`rmse_true_hue`), and the mean over the colour runs (the grey `camera` is 0 for all);
2. bytes (container, input PNG, JPEG q90, the smallest JPEG as good as the container with
   `decompress`'s default and its quality), seconds per method and the Newton iterations
   (with the stop reason where it is not `tolerance`) of the S¹ methods.
"""
import json
import os
import sys

ORDER = ["real", "cossin", "s1", "s1-edges", "s1-chroma", "chroma-vector"]
S1 = ["s1", "s1-edges", "s1-chroma"]


def load(path):
    with open(path) as f:
        r = json.load(f)
    r["name"] = os.path.basename(r["image"]).split(".")[0].split("_")[0]
    r["by"] = {x["method"]: x for x in r["methods"]}
    return r


def rmse_row(r):
    m = r["by"]
    best = min(round(m[k]["rmse"], 4) for k in ORDER)
    cells = []
    for k in ORDER:
        v = round(m[k]["rmse"], 4)
        cells.append(f"**{v:.4f}**" if v == best and best > 0 else f"{v:.4f}")
    size = f"{r['width']}×{r['height']}"
    return [r["name"], size, str(r["samples"]), *cells, f"{r['rmse_true_hue']:.4f}"]


def bytes_row(r):
    m = r["by"]

    def its(k):
        x = m[k]
        s = str(x["iterations"])
        return s if x["stop"] == "tolerance" else f"{s} {x['stop']}"

    b = r["bytes"]
    j = b["jpeg_matching"]
    match = f"{j['bytes']} (q{j['quality']})" if j["quality"] is not None else "–"
    size = f"{r['width']}×{r['height']}"
    seconds = " / ".join(f"{m[k]['seconds']:.1f}" for k in ORDER)
    return [r["name"], size, str(b["container"]), str(b["input_file"]), str(b["jpeg_q90"]),
            match, f"{seconds} ({', '.join(its(k) for k in S1)})"]


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


if __name__ == "__main__":
    reports = [load(p) for p in sys.argv[1:]]
    print(table(["image", "size", "samples", *[f"`{k}`" for k in ORDER], "true H"],
                [rmse_row(r) for r in reports]))
    colour = [r for r in reports if r["name"] != "camera"]
    means = [sum(r["by"][k]["rmse"] for r in colour) / len(colour) for k in ORDER]
    wins = [sum(1 for r in colour
                if round(r["by"][k]["rmse"], 4) == min(round(r["by"][q]["rmse"], 4) for q in ORDER))
            for k in ORDER]
    print(f"| mean of the {len(colour)} colour runs | | | "
          + " | ".join(f"{v:.4f}" for v in means) + " | |")
    print("| best (ties count for each) | | | " + " | ".join(str(w) for w in wins) + " | |")
    print()
    print(table(["image", "size", "container B", "input PNG B", "JPEG q90 B",
                 "JPEG as good B", "seconds " + " / ".join(ORDER) + " (Newton steps "
                 + ", ".join(S1) + ")"],
                [bytes_row(r) for r in reports]))
