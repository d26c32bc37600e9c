# A search for the hard world, beyond the paper (docs/balance.md "Tuning for the hard world:
# configs/hard.yaml"):
# the controller with its lateral balance on (hunter_env/control/balance.py), the robust
# search's space plus the balance's gains as genes, every genome scored on K = 10 scenarios,
# one per variant below: the frontier's families (evolve/evaluation/frontier.py) one or two
# levels past where the default gait with balance stops, on tuning seeds (the frontier's
# held-out seeds lie apart). Fitness S_finish ranks finishing first: 100 x the share of the
# course covered, plus 10 000 + S_t for a finish (hunter_env/task/score.py finish_score);
# Eq (4)'s S_t alone ranks a stall on the slope above a finish (docs/balance.md measures it).
# The search is CMA-ES in the gene box (beyond the paper; the GA's run is in docs/balance.md).
#   evolve run configs/hard.yaml
#   evolve frontier runs/hard-<timestamp> default+balance --out frontier-hard
# configs/hard_best.json is this config's best, as its run of 2026-12-24 found it (docs/balance.md).
name: hard
env:
  id: HunterSlope-v1
  kwargs:
    lateral_balance: true
genes:
  stride_m:           {low: 0.065, high: 0.085}
  foot_height_m:      {low: 0.020, high: 0.060}
  initial_position_m: {low: 0.44,  high: 0.45}
  bending_m:          {low: 0.11,  high: 0.14}
  mass_kg:            {low: 5.0,   high: 40.0}
  stiffness_n_per_m:  {low: 1500.0, high: 4500.0}
  gait.period_s:      {low: 0.6,   high: 0.9}
  gait.gamma:         {low: 1.0,   high: 8.0}
  gait.beta:          {low: 3.0,   high: 20.0}
  # the lateral balance's gains, each over its whole box (names.GAIT_OPTION_*)
  gait.balance_velocity_gain_s:            {low: 0.0, high: 0.5}
  gait.balance_roll_gain_m_per_rad:        {low: 0.0, high: 1.0}
  gait.balance_roll_rate_gain_m_s_per_rad: {low: 0.0, high: 0.1}
  gait.balance_tilt_gain_m_per_rad:        {low: 0.0, high: 1.0}
  gait.level_roll_gain_m_per_rad:          {low: 0.0, high: 0.4}
fitness: S_finish     # beyond the paper: finishing first, then S_t (configs/yaw.yaml keeps S_t)
evaluation:
  scenarios: 10       # K: one per variant
  aggregate: mean
  randomize:
    reset_noise_scale: 0.02
  variants:           # scenario i runs variants[i % 10], on top of env.kwargs and randomize
    - {course: [[1.5, 0.0], [1.5, 20.0], [2.0, 0.0]], friction_range: [0.55, 0.65]}   # slope up
    - {course: [[1.5, 0.0], [1.5, -30.0], [2.0, 0.0]], friction_range: [0.55, 0.65]}  # down
    - {course: slope1, friction: 0.35}                                                # friction
    - {course: {kind: stairs, rise_m: 0.03, count: 1}, friction_range: [0.55, 0.65]}  # a step
    - {course: {kind: cross_slope, lateral_deg: 17.5, base: flat}, friction_range: [0.55, 0.65]}
    - {course: {kind: cross_slope, lateral_deg: 12.5, base: slope1}, friction_range: [0.55, 0.65]}
    - course: flat    # a 25 N s push at a random phase of the fourth cycle, to the left
      friction_range: [0.55, 0.65]
      pushes: [{impulse_n_s: 25.0, direction_deg: 90.0, duration_ms: 100.0, cycle: 3, phase: [0.0, 1.0]}]
    - course: flat    # and to the right
      friction_range: [0.55, 0.65]
      pushes: [{impulse_n_s: 25.0, direction_deg: -90.0, duration_ms: 100.0, cycle: 3, phase: [0.0, 1.0]}]
    - {course: {kind: rough, amplitude_m: 0.05, base: flat}, friction_range: [0.55, 0.65]}
    - {course: [[1.5, 0.0], [1.5, 20.0], [2.0, 0.0]], friction: 0.5, trunk_mass_scale_range: [1.2, 1.2]}
ga:                   # CMA-ES, not the paper's GA (docs/evolve.md "The search strategy"): at
  strategy: cma       # equal budgets on this config it found gaits that finish more held-out
  cma_sigma: 0.3      # scenarios (docs/balance.md); --set ga.strategy=ga runs Table I's GA
  generations: 20
  population: 16      # lambda, Table I's 16
  hall_of_fame: 5
  reuse_fitness: true
seed: 1
workers: 2
backend: process
output_dir: runs
