animal_id: D
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 104
input:
  animal_id: D
  rest_length_mm: 1.41
  hill:
    k1: 2.62474895231351
    k2: 4.678799165216513
    k3: 14.2
    Fmax: 116.0
    A: 10.3
    B: 0.12
    curv_hyp: 6.22
    vmax_inf: 7.05
    v0: 0.26
    c_neg: -1.68
    c_pos: 0.5
  activation:
    fast_rise_s: 0.013546298180678325
    fast_decay_s: 0.03166871730660418
    slow_rise_s: 0.07076913020606489
    slow_decay_s: 0.5729024089292409
    slow_fraction: 0.13162513182003577
  passive:
    equilibrium_fraction: 0.21234501052577454
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.14571340453773385
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
