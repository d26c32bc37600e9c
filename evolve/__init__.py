"""evolve: a DEAP genetic algorithm that tunes the gait of a Gymnasium env (the ``evolve`` command).

One subpackage per tier; a module imports only from its own tier or the tiers below it, and the
imports have no cycle, function-local ones included (tests/evolve/test_structure.py):

    ``cli``         the subcommands, registered explicitly; parsing and dispatch only
    paper/          the reproduction of the paper (``evolve reproduce``)
    commands/       what each command does and prints: run/resume/replay/show, evaluate, bench,
                    the summary, the replay, figures and tables
    ga/             the GA: the generational loop, DEAP's toolbox, checkpoints, the run's files,
                    its progress line
    evaluation/     the evaluation engines: fitness, scenarios, stratified seeds, worker
                    processes, the process pool, the Dask cluster
    config/         what a run is: the config schema and its checks against the env, loading,
                    YAML, --set overrides, the bundled configs, the genome, the env lookup, errors
    records/        what a result is stored with: files written whole, the code's provenance

The GA core (``ga/`` and below) imports no plotting and no command.
"""
