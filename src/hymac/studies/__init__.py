"""Studies on top of the analyses: motor sizing from a catalogue, design sweeps on Dask
and optimisation of motions and drive trains (ARCHITECTURE.md: ``studies/``).

Public API
----------
:mod:`hymac.studies.sizing`
    ``SizingRules``, ``check_motor``, ``select_motor``, ``with_rotor``, ``load_inertia``,
    ``regeneration`` -- the checks of one requirement against catalogue motors.
:mod:`hymac.studies.size_rig`
    ``size_rig(rig, catalogue, motions=None, rules=SizingRules())``, ``size_motion`` --
    every motion and arrangement, with the hybrid-vs-programmable verdict.
:mod:`hymac.studies.study`
    ``load_study(path)``, ``parse_study(mapping)``, ``design_matrix(study)`` -- study files.
:mod:`hymac.studies.evaluate`
    ``evaluate_designs(study, ids, X)`` -- one row of figures per design.
:mod:`hymac.studies.sweep`
    ``run_sweep(study, out_dir, scheduler="local", workers=2)`` -- chunked, resumable.
:mod:`hymac.studies.optimise`
    ``optimise(study)`` -- single- and two-objective optimisation.
:mod:`hymac.studies.command`
    The CLI glue (``add_*_arguments``, ``main_*``).

Figures live in :mod:`hymac.studies.figures` (matplotlib, Agg), files in
:mod:`hymac.studies.outputs`, :mod:`hymac.studies.sweep_report`,
:mod:`hymac.studies.optimise_report`.
"""
