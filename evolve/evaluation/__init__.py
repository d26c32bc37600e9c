"""Where and how a genome is scored (imports only :mod:`evolve.config` and below).

- ``fitness``: one genome -> its K scenarios' episodes -> one result (EvalSpec, EvalResult)
- ``scenarios``: a run's scenarios and their reset seeds (tuning, held out), the aggregation of
  K fitnesses, an episode's outcome
- ``strata``: the stratified choice of K tuning seeds over (first slope angle, friction)
- ``workers``: a worker process's envs, each built once, and its life tied to the parent's
- ``backends``: one interface to the engines; the process backend
- ``batch``: a list of genomes evaluated on N workers, with timings (evolve bench); a list of
  single episodes in chunks that show progress (evaluate, frontier)
- ``frontier``: the frontier benchmark's rules: families of levels, adaptive ladders, the
  Wilson interval, a gait's frontier
- ``pool``: the process backend's worker processes (one evaluation at a time each, a pipe each),
  the per-batch bookkeeping, the evaluation timeout
- ``dask_backend``: the Dask backend (imported only when chosen)
- ``dask_worker``: what runs inside its workers: the env plugin, the task wrapper, the kill
  when the parent dies
- ``policy``: a policy (a callable obs -> action, or a Stable-Baselines3 model file) judged on
  held-out scenarios like a gait
"""
