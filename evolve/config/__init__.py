"""What a run is: its config, checked, and what it names (imports only :mod:`evolve.records`).

- ``schema``: the run config's pydantic schema (RunConfig, its fingerprint)
- ``evaluation``: the config's ``evaluation`` section (scenarios, randomization, aggregation)
- ``env_checks``: the config against its env (action and gait-option contracts, kwargs, probe)
- ``load``: read, override and validate a config file; a run directory's config
- ``engines``: the evaluation engines a config may name and their optional packages
- ``envs``: the env a run tunes: registry look-up through its declared contracts, made, probed
- ``genome``: genes and fixed values -> the env's action and the reset's gait options; named
  random streams
- ``validation``: the strict pydantic types and model base; pydantic errors as ConfigIssues
- ``yamlio``, ``overrides``: YAML 1.2 in and out; ``--set key.path=value``
- ``bundled``: the configs shipped with the package (the data package ``evolve.config.files``,
  the repository's configs/), by name
- ``errors``: ConfigIssue, ConfigError (exit 2), the exit codes
"""
