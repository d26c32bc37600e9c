# The impedance search of Sec III.A: M and K, with critical damping B = 2 sqrt(M K) (the env's
# default), scored on stability alone (S_theta), on flat ground. The paper found M 18.43 kg,
# K 2857.54 N/m (B 458.97 N s/m).
#   evolve run configs/impedance.yaml
name: impedance
env:
  id: HunterFlat-v1
  kwargs: {}
genes:
  mass_kg:           {low: 5.0,    high: 40.0}
  stiffness_n_per_m: {low: 1500.0, high: 4500.0}
# the trajectory of the paper's Sec III.E simulation, held fixed, with the controller's default
# foot height 0.03 m (the paper's is 0.080 m: hunter_env/assets/README.md "Deviations")
fixed:
  stride_m: 0.082
  foot_height_m: 0.03
  initial_position_m: 0.445
  bending_m: 0.134
fitness: S_theta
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
