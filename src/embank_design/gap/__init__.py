"""Sim-to-real gap diagnosis (DESIGN §10).

effects.py       the effect library: seven switchable DEM extensions and the runner hooks
observations.py  observation CSVs (shared/data/README.md schema) → conditions in SI
surrogate.py     a smooth surrogate of the DEM + effects, fitted from an effect campaign
where.py         residuals per output and regime, against the noise; location in the embankment
diagnose.py      where / which / how far on the surrogate (`gap diagnose --fast`)
paired.py        the paired DEM design at the observed conditions (the default): runs, responses, noise
paired_diagnose.py  which / how far on the paired design; outcomes as data; out of library
where_paired.py  where, from the set's own paired runs
pool.py          the blind check's fixed pool of off-grid conditions
resim.py         DEM re-simulation of held-out observations before/after the best effect
truth.py         the blind check's hidden truth (never imported by the diagnosis)
check.py         the blind check: trials, identification rates, confusion, shrink
charts.py, api.py  charts and what the CLI calls
"""
