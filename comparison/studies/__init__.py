"""One-off studies: diagnostics run once to answer a question, not part of ``twistwing validate``.

Each module has ``run(outdir, ...) -> results`` and runs by one command, ``python -m comparison.studies.<name>
--out DIR``; its findings are written up in ``docs/`` (see docs/README.md):

* :mod:`comparison.studies.soft_wing_investigation` -- why rom and the plate differ for the soft wings
  (E = 1e5, 1e6 Pa): ``docs/validation/soft_wing_investigation.md``;
* :mod:`comparison.studies.periodic_check` -- the periodic steady state against the paper's transient cycles, and
  what the optimiser evaluates: ``docs/optimisation/periodic.md``.
"""
