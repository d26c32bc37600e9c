"""The genetic algorithm (imports only :mod:`evolve.evaluation` and below; no plotting).

- ``run``: the generational loop (DEAP's eaSimple with elitism), a new run, a resumed one
- ``toolbox``: DEAP's creator classes, toolbox, statistics, hall of fame
- ``checkpoint``: the GA state after a generation, saved, listed, loaded; the resume check
- ``checkpoint_format``: the checkpoint file: the GA state as JSON data, version, checksum; the
  strict reader that rebuilds the DEAP individuals
- ``outputs``: the run directory: config.yaml, versions.json, logbook.csv, hall_of_fame.json,
  best.json (and its one reader), run.log; the run directory's lock
- ``progress``: the one-line progress report of a generation; printing that a closed stdout
  never stops
"""
