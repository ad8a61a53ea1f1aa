animal_id: H
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 108
input:
  animal_id: H
  rest_length_mm: 1.41
  hill:
    k1: 1.8157655817977516
    k2: 5.067025166725351
    k3: 31.2
    Fmax: 132.0
    A: 8.1
    B: 0.17
    curv_hyp: 5.13
    vmax_inf: 5.66
    v0: 1.06
    c_neg: -1.68
    c_pos: 0.5
  activation:
    fast_rise_s: 0.010963824637158736
    fast_decay_s: 0.03734692440546638
    slow_rise_s: 0.05277252872300999
    slow_decay_s: 0.4870983176734525
    slow_fraction: 0.1490359261456129
  passive:
    equilibrium_fraction: 0.2502009303832227
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.07044622408840742
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
