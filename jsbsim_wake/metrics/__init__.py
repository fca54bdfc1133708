"""Run metrics defined once: change against solo, per phase (:mod:`.solo`), and the
full-rate per-step history the run summary and the sweeps compute them from
(:mod:`.history`)."""
