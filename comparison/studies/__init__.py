"""One-off studies: diagnostics run once to answer a question, not part of ``twistwing validate``.

Each module has ``run(outdir, ...) -> results`` and runs by one command, ``python -m comparison.studies.<name>
--out DIR``; its findings are written up in ``docs/`` (see docs/README.md):

* :mod:`comparison.studies.soft_wing_investigation` -- why rom and the plate differ for the soft wings
  (E = 1e5, 1e6 Pa): ``docs/validation/soft_wing_investigation.md``;
* :mod:`comparison.studies.periodic_check` -- the periodic steady state against the paper's transient cycles, and
  what the optimiser evaluates: ``docs/optimisation/periodic.md``;
* :mod:`comparison.studies.pitch_limits` -- how Cases 2 and 3 move with a tip-pitch limit of 85, 88 and 89.9 deg:
  ``docs/optimisation/README.md``;
* :mod:`comparison.studies.enriched_orders` -- the enriched model's field orders and bending measure, statically,
  in air and in vacuo (the study that chose its defaults): ``docs/validation/enriched_dynamic.md``;
* :mod:`comparison.studies.step_convergence` -- the plate's, the paper model's and the enriched model's step
  convergence on the soft Fig. 4 wings: ``docs/validation/enriched_dynamic.md``;
* :mod:`comparison.studies.enriched_gap` -- the enriched model's E = 1e5 Pa lift and power gap measured on the
  plate's own motion (loads on the same shape, the structure under the plate's forces):
  ``docs/validation/enriched_gap.md`` (``python -m comparison.studies.enriched_gap OUTDIR``);
* :mod:`comparison.studies.kers_gap` -- where in the cycle the enriched model's E = 1e5 Pa KERS power excess sits
  (the flip at the reversal) and the rates of the chord there: ``docs/validation/enriched_dynamic.md``.
"""
from __future__ import annotations


def study_main(module: str, doc: str, run, default_out: str, out_help: str, argv=None) -> int:
    """The command line every study shares: ``python -m comparison.studies.<name> [--out DIR] [--quiet]``."""
    import argparse

    p = argparse.ArgumentParser(prog=f"python -m {module}", description=doc.splitlines()[0], allow_abbrev=False)
    p.add_argument("--out", metavar="DIR", default=default_out, help=f"{out_help} ({default_out})")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    a = p.parse_args(argv)
    run(a.out, quiet=a.quiet)
    return 0
