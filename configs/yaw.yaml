# The paper's trajectory search (Sec II.D, Table I) on slope model 1 (flat -> 15 deg -> flat):
# every genome is scored on one deterministic episode (no evaluation section: K = 1, no
# randomization). configs/robust.yaml is the same search over randomized scenarios.
#   evolve run configs/yaw.yaml
#   evolve evaluate runs/yaw-<timestamp>      (held-out randomized slope1 and slope2 variants)
name: yaw
env:
  id: HunterSlope-v1
  # max_episode_steps: null   -> the registered limit (one env step = one gait cycle)
  # Sec II's conditions (docs/paper.md, "The trajectory search"): the admittance of Sec III.A on
  # with the fixed M and K below, Sec III.C's yaw control off (no variable impedance, Eq (10), and
  # so no thrust). The paper tunes the trajectory before adding its yaw control: "the trajectory
  # ... is optimized by EA to reduce the yaw angle" (Sec II.D), and Sec III.C comes after.
  kwargs:
    variable_impedance: false
# Table I: the four trajectory genes and their bounds (m)
genes:
  stride_m:           {low: 0.065, high: 0.085}
  foot_height_m:      {low: 0.03,  high: 0.06}
  initial_position_m: {low: 0.44,  high: 0.45}
  bending_m:          {low: 0.11,  high: 0.14}
# the impedance of Sec III.A, held fixed during the trajectory search
fixed:
  mass_kg: 18.0
  stiffness_n_per_m: 3000.0
fitness: S_t          # Eq (4): S_theta + S_vmin + S_vmax
ga:
  generations: 30     # Table I (generation 1 is the random initial population)
  population: 16      # Table I
  crossover_prob: 0.9 # Table I: a pair is mated by bounded simulated binary crossover
  mutation_prob: 1.0  # every offspring goes through bounded polynomial mutation, and
  gene_mutation_prob: 0.1  # each of its genes is perturbed with Table I's probability 0.1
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
