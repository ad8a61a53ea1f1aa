animal_id: E
generator:
  name: insectmodel.virtual_lab
  version: 1.4.0
  seed: 105
input:
  animal_id: E
  rest_length_mm: 1.41
  hill:
    k1: 1.9777514935505844
    k2: 4.721697065935722
    k3: 12.1
    Fmax: 189.0
    A: 8.1
    B: 0.2
    curv_hyp: 4.51
    vmax_inf: 6.58
    v0: 1.04
    c_neg: -1.63
    c_pos: 0.5
  activation:
    fast_rise_s: 0.01057428070889932
    fast_decay_s: 0.04212240042054334
    slow_rise_s: 0.0580676639272084
    slow_decay_s: 0.5053949862582973
    slow_fraction: 0.11125193545961817
  passive:
    equilibrium_fraction: 0.2380576999397226
    relaxation_time_s:
    - 0.5
    - 5.0
    - 50.0
    relaxation_weights:
    - 0.5
    - 0.35
    - 0.15
  session_fatigue: 0.06056974453109522
  ce_damping_mN_s_per_mm: 0.5
ideal_fit:
  how: 'not stored here: the fits stage runs the thesis''s procedures on a noise-free
    regeneration (insectmodel.virtual_lab.generate_animal(..., noise=False)) and compares
    recovered parameters with those values'
