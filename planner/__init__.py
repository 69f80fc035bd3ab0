"""ftplan's task level: problem files, the fault-tolerance angle γ (sweep, roots, grasp choice),
the Cartesian line, time parameterization and verification, the CLI and plots.

It builds on :mod:`robot` (which knows arms and nothing of tasks). Its modules arrive with the
γ-search, trajectory and interface issues; see ``../shared/design.md`` §3 for the contract.
"""
