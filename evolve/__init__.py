"""evolve: a DEAP genetic algorithm that tunes the gait of a Gymnasium env (the ``evolve`` command).

The modules, arrows pointing down (a test checks that the imports form a DAG and that the GA core
imports no plotting):

- ``cli``: the subcommands, registered explicitly; parsing and dispatch only
- ``commands``: what run, resume, replay and show do and print; the run lock taken; fitness.png
- ``run``: the GA loop (DEAP's eaSimple with elitism), a new run, a resumed one
- ``checkpoint``: the GA state after a generation, saved, listed, loaded; the resume check: the
  newest checkpoint that loads, temporaries of interrupted writes removed, pickles refused
- ``checkpoint_format``: the checkpoint file: the GA state as JSON data, version, checksum; the
  strict reader that rebuilds the DEAP individuals
- ``outputs``: the run directory: config.yaml, versions.json, logbook.csv, hall_of_fame.json,
  best.json (and its one reader), run.log; the run directory's lock (one process per run)
- ``progress``: the one-line progress report of a generation; printing that a closed stdout
  never stops
- ``toolbox``: DEAP's creator classes, toolbox, statistics, hall of fame
- ``backends``, ``dask_backend``: where evaluations run (a process pool, a Dask cluster)
- ``pool``: the process backend's worker processes (one evaluation at a time each, a pipe each),
  the per-batch bookkeeping, the evaluation timeout
- ``fitness``: one genome -> its K scenarios' episodes -> one result (EvalSpec, EvalResult)
- ``scenarios``: the config's ``evaluation`` section, the scenarios and their reset seeds
  (tuning and held-out), the aggregation of K fitnesses, an episode's outcome
- ``strata``: the stratified choice of K tuning seeds over (first slope angle, friction)
- ``workers``: a worker process's envs, each built once, and its life tied to the parent's
- ``genome``: genes and fixed values -> the env's action and the reset's gait options; named
  random streams
- ``config``: the run config's schema, its validation (against the env too), loading
- ``validation``: the strict pydantic field types, and their errors for a user
- ``yamlio``, ``overrides``: YAML 1.2 in and out; ``--set key.path=value``
- ``envs``: env lookup through the entry point's ``action_contract()`` and
  ``gait_option_contract()``; make, probe, a seed's randomization draw
- ``provenance``: package versions and source hashes of a result
- ``atomicio``: files written whole or not at all, with the umask's permissions
- ``bundled``: the configs shipped with the package, by name
- ``errors``: ConfigIssue, ConfigError (exit 2), the exit codes

On top of these: the reporting (``summary``: evolve show; ``replay``: evolve replay, the run's
scenario 0 again; ``plots``: every figure; ``tables``: text and markdown tables), ``evaluate``
(evolve evaluate, the held-out test of a tuned gait), ``bench`` (evolve bench) and the paper's
reproduction (``paper/``).
"""
