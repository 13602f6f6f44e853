"""``twistwing validate``: run the whole validation (static Fig. 6, twist order Fig. 4, rom vs reference
dynamics, timing) and write DIR/report.md and DIR/summary.json."""
from __future__ import annotations


def _run(a) -> int:
    import sys

    from .report import run

    summ = run(a.out, quick=a.quick, reference=False if a.no_reference else None)
    if not summ["complete"]:
        sys.stderr.write(f"twistwing validate: incomplete: {len(summ['missing'])} requested part(s) did not run "
                         f"(summary.json 'missing')\n")
        return 3
    return 0


def register(sub) -> None:
    p = sub.add_parser("validate", help="reproduce the paper's checks and cross-check rom against the reference",
                       allow_abbrev=False)
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (report.md, summary.json, figures); locked while the run writes it, "
                        "summary.json says complete: true only when every part ran")
    p.add_argument("--quick", action="store_true",
                   help="reduced set (coarse meshes, fewer Young's moduli, fewer steps): at most ~3 minutes")
    p.add_argument("--no-reference", action="store_true",
                   help="rom only (the reference columns are left empty)")
    p.set_defaults(func=_run)
