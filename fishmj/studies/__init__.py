"""Studies over grids of episodes: the sim-to-sim robustness study and suite-style evaluation.

``grid`` runs cells in parallel with resumable JSONL results, ``cells`` runs and scores one
episode, ``stats`` holds IQM / bootstrap / probability of improvement, ``report`` the shared
tables and JSON, ``plots`` the figures, ``options`` the shared CLI options, and ``robustness``
and ``evaluate`` the two studies.
"""
