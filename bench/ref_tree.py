"""The source tree of an earlier commit, for the benchmarks that time it beside this tree in the same run
(``--ref COMMIT``): ``git archive`` into a folder under the temporary directory, kept (with the numba cache its
first run writes) so that a second benchmark of the same commit starts warm."""
from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def extract(commit: str) -> Path:
    """The folder holding ``git archive`` of ``commit`` (made on the first call for that commit)."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", commit], check=True,
                         capture_output=True, text=True).stdout.strip()
    dest = Path(tempfile.gettempdir()) / f"twistwing-bench-ref-{sha}"
    if not ((dest / "rom").is_dir() and (dest / "reference").is_dir()):
        dest.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", sha], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest
