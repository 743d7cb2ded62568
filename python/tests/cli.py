"""The eells CLI, for the tests that check that Python and the CLI give the same messages."""

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Optional


def cli() -> Optional[str]:
    """The CLI binary if it has been built (cargo build / cargo test), else None."""
    if os.environ.get("EELLS_CLI"):
        return os.environ["EELLS_CLI"]
    root = Path(__file__).resolve().parents[2] / "target"
    for profile in ("release", "debug"):
        exe = root / profile / "eells"
        if exe.is_file():
            return str(exe)
    return shutil.which("eells")


def cli_message(tmp_path: Path, problem: dict) -> Optional[str]:
    """What `eells fit` prints on stderr for `problem` (a problem file), which it must refuse;
    None without a CLI binary."""
    exe = cli()
    if exe is None:
        return None
    path = tmp_path / "p.json"
    path.write_text(json.dumps(problem))
    run = subprocess.run(
        [exe, "fit", str(path), "--out", str(tmp_path / "r.json")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode != 0, run.stderr
    return run.stderr.strip()


def cli_fit(tmp_path: Path, problem: dict, *flags: str) -> Optional[tuple]:
    """(RESULT.json as a dict, the `warning:` lines on stderr without their prefix) of
    `eells fit` on `problem`, which it must accept; None without a CLI binary."""
    exe = cli()
    if exe is None:
        return None
    path = tmp_path / "p.json"
    out = tmp_path / "r.json"
    path.write_text(json.dumps(problem))
    run = subprocess.run(
        [exe, "fit", str(path), "--out", str(out), *flags],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 0, run.stderr
    lines = [l[len("warning: "):] for l in run.stderr.splitlines() if l.startswith("warning: ")]
    return json.loads(out.read_text()), lines
