# A tiny run for tests and a first try: 4 individuals, 2 generations, 3-cycle episodes.
#   evolve run configs/smoke.yaml --out /tmp/smoke
name: smoke
env:
  id: HunterSlope-v1
  max_episode_steps: 3
  kwargs: {}
genes:
  stride_m:           {low: 0.065, high: 0.085}
  foot_height_m:      {low: 0.03,  high: 0.06}
  initial_position_m: {low: 0.44,  high: 0.45}
  bending_m:          {low: 0.11,  high: 0.14}
fixed:
  mass_kg: 18.0
  stiffness_n_per_m: 3000.0
fitness: S_t
ga:
  generations: 2
  population: 4
  crossover_prob: 0.9
  mutation_prob: 1.0
  gene_mutation_prob: 0.1
  tournament_size: 2
  elitism: 1
  hall_of_fame: 3
seed: 7
workers: 2
backend: process
output_dir: runs
