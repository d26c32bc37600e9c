"""The genetic algorithm (imports only :mod:`evolve.evaluation` and below; no plotting).

- ``run``: the generational loop (DEAP's eaSimple with elitism), a new run, a resumed one
- ``cmaes``: ``ga.strategy: cma``, DEAP's CMA-ES in the unit cube: its state as plain data,
  a generation's samples, its update (beyond the paper)
- ``toolbox``: DEAP's creator classes, toolbox, statistics, hall of fame
- ``checkpoint``: the GA state after a generation, saved, listed, loaded; the resume check
- ``checkpoint_format``: the checkpoint file: the GA state as JSON data, version, checksum; the
  strict reader that rebuilds the DEAP individuals
- ``checkpoint_fit``: a checkpoint against its run's config (genes, bounds, population, fitness,
  K, generation, logbook, random state, CMA-ES's state) and the size its run can write
- ``outputs``: the files a run writes after each generation: config.yaml, versions.json,
  logbook.csv, hall_of_fame.json, best.json
- ``run_versions``: versions.json: the code versions each generation range ran under; the check
  of versions.json against the checkpoint a resume continues from
- ``best``: best.json read back, checked (the one reader; its episode against its env)
- ``run_dir``: the run directory made, locked (one process per run), logged to (run.log)
- ``progress``: the one-line progress report of a generation; printing that a closed stdout
  never stops
"""
