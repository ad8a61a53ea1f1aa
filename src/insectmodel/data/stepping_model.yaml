# Modelling choices of the Chapter 2 stepping model that the thesis does NOT print.
# (Thesis values - Table 2.1 sizes/masses, Tables 2.4/2.5/2.7/2.9/2.11 - are in thesis_reference.yaml.)
# Every choice is explained in docs/stepping.md. Units: mm, kg (so that force is mN and torque
# mN*mm), s, degrees. config/config.yaml `stepping: model:` may override any key.

gravity_mm_s2: 9810.0

trunk:
  radius: 1.25            # mm; Carausius thorax is 2-3 mm wide
leg_insertion_x:          # mm along the trunk axis from the trunk centre (anterior +), cf. Cruse 1976 segment lengths
  front: 31.0
  middle: 13.0
  hind: 1.0
segment_radius:           # mm (capsule radius; the tibia's distal hemisphere is the tarsus)
  coxa: 0.6
  femur: 0.45
  tibia: 0.3

# Resting posture [alpha, beta, gamma] in degrees (angle conventions: docs/errata.md):
# alpha  thorax-coxa, 0 = leg perpendicular to the body axis, + = protraction (anterior)
# beta   coxa-trochanter, 0 = femur horizontal, + = depression (femur down)
# gamma  femur-tibia, 0 = tibia in line with the femur, + = flexion
# The five supporting legs are held here by co-contraction; the muscles' rest length l0 is
# reached at this posture, so equal activation of an antagonist pair holds it.
rest_posture:
  front: [30.0, -20.0, 100.0]
  middle: [0.0, -20.0, 100.0]
  hind: [-20.0, -20.0, 100.0]
joint_range:              # degrees, [min, max]; hard limits of the hinge joints
  alpha: [-80.0, 90.0]
  beta: [-80.0, 60.0]
  gamma: [10.0, 160.0]

# Simplified Hill-type muscle (section 2.2.2): F = a * Fmax * (1 + k_l*(l - l0)/l0 - v/vmax),
# F >= 0, v = shortening velocity; torque = r * F.  One parameter set per joint (both antagonists).
muscle:
  alpha: {fmax: 250.0, moment_arm: 0.4, l0: 2.0, k_l: 4.0, vmax: 4.0}
  beta:  {fmax: 100.0, moment_arm: 0.4, l0: 2.0, k_l: 4.0, vmax: 4.0}
  gamma: {fmax: 100.0, moment_arm: 0.4, l0: 2.0, k_l: 4.0, vmax: 4.0}
# passive joint viscoelasticity (cuticle, membranes, passive muscle), per joint
# per-muscle scale of fmax (antagonists of one joint may differ in strength)
fmax_scale: {pro: 1.0, ret: 1.0, dep: 1.0, lev: 1.0, flx: 1.0, ext: 1.0}
passive:
  alpha: {stiffness_mN_mm_rad: 30.0, damping_mN_mm_s_rad: 4.0}
  beta: {stiffness_mN_mm_rad: 2.0, damping_mN_mm_s_rad: 4.0}
  gamma: {stiffness_mN_mm_rad: 2.0, damping_mN_mm_s_rad: 4.0}
integrator: implicitfast
armature_kg_mm2: {alpha: 0.01, beta: 0.01, gamma: 0.2}
# per leg type overrides of muscle / fmax_scale / passive / armature_kg_mm2
# front: weaker depressor (Table 2.5 front depression 1.1 + d + h otherwise lifts the trunk's front off
# the supporting legs), weaker flexor (front flexion 3.4), stronger TC (retraction 10 deg further to
# its PEP), more FT armature (docs/stepping.md)
leg_overrides:
  front:
    fmax_scale: {dep: 0.85, flx: 0.5}
    muscle: {alpha: {fmax: 450.0}}
    armature_kg_mm2: {gamma: 0.4}
  middle: {}
  # hind: stronger CT muscles (section 2.4.2: "the hind leg generally needs to produce more force"),
  # levator 2x the depressor so that the swing lifts against the 0.51 l(gamma) depressor co-activation
  # of Table 2.5; near-zero passive FT forces so that the 0.02/0.01 swing flexion moves the tibia
  hind:
    fmax_scale: {lev: 4.0, dep: 2.0}
    passive: {gamma: {stiffness_mN_mm_rad: 0.5, damping_mN_mm_s_rad: 0.2}}
    muscle: {alpha: {fmax: 400.0}}
# supporting legs: all six muscles at this activation (strong co-contraction)
hold_activation: 15.0

contact:
  friction: 1.0           # supporting legs; the stepping leg is frictionless (condim 1)
  solref: [0.02, 1.0]
  solimp: [0.9, 0.95, 0.1]
# ground contact signal GC = normal force on the tarsus above this (GC also stands for strain, Table 2.3)
ground_contact_force_mN: 0.8
touch_site_radius: 0.45   # mm, sphere around the tarsus in which contact counts as ground contact

# Active-reaction velocity criterion (Table 2.3: AR needs "angular velocity of FT is small"); the
# thesis prints no value.  AR needs |d gamma/dt| below this.
ar_flexion_velocity_deg_s: 300.0

# hind leg: evaluate l(x), d(x) at 180 - gamma like the printed hind thresholds (docs/errata.md)
hind_mirror_magnitude: false

settle_s: 0.5             # all legs held before the controller starts

# FT velocity as the femoral chordotonal organ senses it (AR's velocity part, Table 2.3): first-order
# low-pass of this time constant (s; 0 = the instantaneous joint velocity).  Makes the AR/not-AR
# switching independent of the time step.  The value is a working point, not a measured fCO
# constant: the front leg conforms only for about 50-55 ms at v_AR 300 deg/s (45 and 60 ms fail;
# docs/stepping.md, Gaps);
# middle legs are unaffected, the hind leg has no velocity signal.
fco_velocity_tau_s: 0.05
