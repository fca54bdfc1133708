"""Finding an aircraft model's controller gains from its own responses (:mod:`.identify`, :mod:`.design`).

:mod:`.solo` flies one trimmed JSBSim aircraft alone (the project's trim path,
the compiled autopilots, a telemetry row); :mod:`.identify` perturbs it and
fits its roll, pitch, speed and flight-path responses; :mod:`.design` turns
them into PID gains by loop shaping with time-scale separation, and checks
them in closed loop (:mod:`.check`).  ``scripts/tune_gains.py`` runs it all
for every bundled model and writes ``control/gains/<model>[_approach].toml``.
"""
