# The genes of configs/yaw.yaml on slope model 2 (Fig 3b: flat -> 15 deg -> -5 deg ->
# 10 deg -> flat), with every control on (yaw.yaml runs Sec II's conditions; the paper runs no
# search on slope 2).
#   evolve run configs/course.yaml
name: course
env:
  id: HunterCourse-v1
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
  generations: 30
  population: 16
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
