"""The reproduction of the paper (``evolve reproduce``): its simulations re-run, its claims
judged, one report written.

- :mod:`~evolve.paper.facts`: what the paper reports (one home for its numbers);
- :mod:`~evolve.paper.jobs`: one seeded simulation and its read-outs, many on the workers;
- :mod:`~evolve.paper.searches`: the GA searches and sections 1-2 built on them;
- :mod:`~evolve.paper.experiments`: sections 3-6 (ablation, Table II, Fig 10, slope 2);
- :mod:`~evolve.paper.deviations`: section 7, the evidence for the model card's deviations;
- :mod:`~evolve.paper.weights`: section 8, the study of Eq (4)'s weights and its pick rule;
- :mod:`~evolve.paper.weights_sweep`: its simulations, gaits on randomized courses, one row per
  episode;
- :mod:`~evolve.paper.weights_grid`: its offline part, the episodes re-scored under a grid of
  weights;
- :mod:`~evolve.paper.heldout`: section 9, Fig 5 judged on held-out courses (configs/robust.yaml);
- :mod:`~evolve.paper.convergence`: section 10, the outcome across control rates and physics
  timesteps, and the paper's own gait;
- :mod:`~evolve.paper.claims`: the claim rules and their thresholds;
- :mod:`~evolve.paper.report`: report.md and results.json;
- :mod:`~evolve.paper.reproduce`: everything in order; :mod:`~evolve.paper.cli`: the subcommand.
"""
