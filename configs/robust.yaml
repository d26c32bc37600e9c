# A search that generalizes: Table I's GA (the operators and 30 x 16 of configs/yaw.yaml) over a
# widened space, every genome scored on K = 4 randomized variants of slope model 1 (fitness:
# their mean S_t). The variants are drawn by the env at reset (docs/evolve.md "Fitness over
# scenarios"): each sloped segment's angle moved within +-5 deg, friction 0.5-0.9, trunk mass
# x0.9-1.1, joint reset noise 0.02; the same K for every genome of the run (common random
# numbers), none of them a held-out variant of `evolve evaluate`.
#   evolve run configs/robust.yaml
#   evolve evaluate runs/robust-<timestamp>      (held-out slope1 and slope2 variants)
#
# Why wider than Table I, as the research of 2026-12-15 measured it on the model of that day
# (docs/results.md "Robust tuning: what it took"; on the current model the default gait reaches
# 86 % of the held-out slope1 courses and this search's best 100 %:
# docs/results.md "Robust tuning: measured"):
# the default gait fails on first slopes steeper than ~17.5 deg, always when in addition the
# friction is below 0.6 (it slips at the slope's foot, then its heading runs away). No Table I
# gene rescues those courses (one gene at a time: 0-1 of 11 default failures), and a GA over
# Table I's four genes, even with M and K added, reached only 68-80 % of held-out slope1 courses
# (default gait 78 %). What climbs them is outside Table I: a faster period, a lighter impedance
# mass, a lower foot. The space below (9 genes) gave 86-88 % of 50 held-out slope1 courses and
# 92-94 % of slope2 (never tuned on), 88-90 % / 93-94 % over 100; its best gaits: T 0.63-0.74 s,
# M ~12 kg, h_f 0.022-0.027 m, gamma ~3.5, beta ~8.5.
name: robust
env:
  id: HunterSlope-v1
  # max_episode_steps: null   -> the registered limit (one env step = one gait cycle)
  kwargs: {}
genes:
  stride_m:           {low: 0.065, high: 0.085}   # Table I
  # Table I has 0.03-0.06; the most robust gaits found sit at 0.022-0.027 m, below it (the env's
  # bound is 0.020: hunter_env/assets/README.md "Deviations")
  foot_height_m:      {low: 0.020, high: 0.060}
  initial_position_m: {low: 0.44,  high: 0.45}    # Table I
  bending_m:          {low: 0.11,  high: 0.14}    # Table I
  # the impedance (fixed at 18 kg, 3000 N/m in configs/yaw.yaml), searched over the env's box:
  # alone a light M (8 kg) rescued 4 of 11 default failures; the robust gaits have M ~12 kg
  mass_kg:            {low: 5.0,   high: 40.0}
  stiffness_n_per_m:  {low: 1500.0, high: 4500.0}
  # the gait period T (default 0.8 s; the env allows 0.5-1.0): the GA took it to 0.63-0.74 s in
  # the 0.6-0.9 s the research searched (rounded to whole control periods at reset)
  gait.period_s:      {low: 0.6,   high: 0.9}
  # Eq (9)'s gain of the downhill legs' centre shift (default 4): gamma 2 alone rescued 3 of 11
  # default failures and kept every steep pass; a GA given 1.5 as its bound pressed against it,
  # so the range is 1-8
  gait.gamma:         {low: 1.0,   high: 8.0}
  # Eq (7)-(8)'s foot-height compensation gain (default 10): the robust gaits settle at ~8.5-9.4
  gait.beta:          {low: 3.0,   high: 20.0}
fitness: S_t          # Eq (4): S_theta + S_vmin + S_vmax, per scenario
evaluation:
  # K = 4 stratified: the failures live in the steep and slippery corner, which 4-8 random seeds
  # often miss (the first 8 of a seed stream may hold no slope above 17.5 deg); stratified, the
  # 4 courses (seed 1) are (12.5 deg, mu 0.61), (12.7, 0.80), (17.8, 0.60), (17.4, 0.78) (rule:
  # evolve/evaluation/strata.py), and K = 4 gave the held-out level of K = 8 (86-88 % slope1,
  # 92-94 % slope2) at half the episodes: ~1100 for 30 x 16, ~5-7 min on 2 cores
  scenarios: 4        # K episodes per genome
  stratify: true      # the K seeds chosen to cover first-slope angle x friction
  courses: [slope1]   # scenario i runs courses[i % len(courses)]
  aggregate: mean     # mean | min | quantile (with quantile: 0..1)
  randomize:          # the env's domain randomization, drawn at each scenario's reset
    slope_jitter_deg: 5.0
    friction_range: [0.5, 0.9]
    trunk_mass_scale_range: [0.9, 1.1]
    reset_noise_scale: 0.02
ga:
  generations: 30     # Table I (generation 1 is the random initial population)
  population: 16      # Table I
  crossover_prob: 0.9
  mutation_prob: 1.0
  gene_mutation_prob: 0.1
  crossover_eta: 15.0
  mutation_eta: 20.0
  tournament_size: 3
  elitism: 1
  hall_of_fame: 5
  reuse_fitness: true
seed: 1
workers: 2
backend: process
output_dir: runs
