# Modelling choices of the Chapter 2 stepping model that the thesis does NOT print.
# (Thesis values - Table 2.1 sizes/masses, Tables 2.4/2.5/2.7/2.9/2.11 - are in thesis_reference.yaml.)
# Every choice is explained in docs/stepping.md. Units: mm, kg (so that force is mN and torque
# mN*mm), s, degrees. config/config.yaml `stepping: model:` may override any key.

gravity_mm_s2: 9810.0

trunk:
  radius: 1.25            # mm; Carausius thorax is 2-3 mm wide
  # Holder (docs/stepping.md, "Holder"): true fixes the trunk at the pose it takes standing on its six
  # held legs (measured at set-up), as the animal is fixed on a holder above the tread-band in the
  # single-leg preparations section 2.2.2 compares the simulation with.  Needed where the free body is
  # not statically stable on the five supporting legs: with the centre of mass just behind the hind
  # coxae (leg_insertion_x), lifting a hind leg tips the trunk back onto the abdomen's tip (the R3 hip
  # drops from 10.0 to 7.8 mm), though section 2.2.2 has the other legs "stabilize the animal's position".
  held: false
  # With the trunk held, the five supporting legs are mechanically apart from the stepping leg: the trunk
  # does not move, and they touch neither the stepping leg's ground (tread-plate, collision bit 2) nor the
  # stepping leg. `static` welds them at their rest posture (drawn in the video, no joints, contacts or
  # muscles): the same mechanics for the stepping leg at 2-2.6x less cost per step (issue 16). `jointed`
  # simulates them held by co-contraction, as the free-trunk conditions do. The held pose itself is always
  # measured on the free six-legged body (simulate.hold_trunk_where_it_stands).
  supporting_legs_when_held: static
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
  # hind (issue 14; the numbers: docs/errata.md "Table 2.5, hind column: resolved"):
  # - CT muscles stronger (section 2.4.2: "the hind leg generally needs to produce more force"), the
  #   levator 3x the depressor: in the swing (levation row) the depressor co-activation 0.51 l(gamma)
  #   exceeds the levator 4 d(gamma) + 0.1 by up to 2.34x (at FT pos flex, 125 deg), and section 2.4.4
  #   has the leg move down only after FT pos flex, so the levator must be >= 2.34x the depressor;
  #   the depressor 4x: it must keep the tarsus on the plate in stance against the reaction of the
  #   0.96 extensor (with 2x the stance lost contact RDE -> PDE 33 times in 11 s at 50 % activation
  #   noise, with 4x none; chosen with the noise sweep in view, docs/stepping.md "Hind leg");
  # - FT force-length slope k_l 2 and no passive FT stiffness: the swing's flexor/extensor 0.02/0.01
  #   hold the FT where their forces balance, 100 + (0.01/0.03)/(k_l r/l0) rad, which is 123.9 deg
  #   (below FT pos flex 125 deg, so no swing ever ends) with k_l 4, 147.8 deg with k_l 2;
  # - FT armature 0.02 kg mm^2 (80x the tibia's own inertia, 1/10 of the other legs'): with 0.2 the
  #   weak swing muscles decelerate the tibia by only ~11 rad/s^2, so the RLE extension runs on
  #   through the swing (-215 deg/s 0.1 s after lift-off) to the FT limit.
  hind:
    fmax_scale: {lev: 12.0, dep: 4.0}
    muscle: {alpha: {fmax: 400.0}, gamma: {k_l: 2.0}}
    passive: {gamma: {stiffness_mN_mm_rad: 0.0, damping_mN_mm_s_rad: 0.2}}
    armature_kg_mm2: {gamma: 0.02}
# supporting legs: all six muscles at this activation (strong co-contraction)
hold_activation: 15.0

contact:
  friction: 1.0           # supporting legs; the stepping leg is frictionless (condim 1)
  # contact time constant 5 ms (>= 10 dt): with 20 ms the supporting legs sank ~0.7 mm under the stance
  # leg's push and the trunk's roll kept the lifted tarsus on the ground for ~60 ms after levator onset
  solref: [0.005, 1.0]
  solimp: [0.9, 0.95, 0.1]
# ground contact signal GC = normal force on the tarsus above this (GC also stands for strain, Table 2.3)
ground_contact_force_mN: 0.8
# How GC is sensed: "collision" = the stepping tarsus collides with the ground (section 2.4: "Whether
# the leg has ground contact or not can be decided by performing a collision detection inside the
# mechanical simulation"); "force" = its normal force exceeds ground_contact_force_mN.  The force
# threshold changes with the muscle activations within one control update (the constraint force of a
# planted leg follows the muscles at once), so a level-triggered controller chatters at touch-down
# and lift-off; the collision (penetration, a mechanical state) does not jump.
ground_contact_signal: collision
touch_site_radius: 0.45   # mm, sphere around the tarsus in which contact counts as ground contact

# Active-reaction velocity criterion (Table 2.3: AR needs "angular velocity of FT is small"); the
# thesis prints no value.  AR needs |d gamma/dt| below this.
ar_flexion_velocity_deg_s: 300.0

# hind leg: evaluate l(x), d(x) at 180 - gamma like the printed hind thresholds (docs/errata.md)
hind_mirror_magnitude: false

settle_s: 0.5             # all legs held before the controller starts

# FT velocity as the femoral chordotonal organ senses it (AR's velocity part, Table 2.3): first-order
# low-pass of this time constant (s; 0 = the instantaneous joint velocity, every condition now).  The
# issue-6 front leg needed 50 ms (a working point, not a measured fCO constant; docs/stepping.md).
fco_velocity_tau_s: 0.0

# Ground under the stepping leg (docs/stepping.md, "Ground").  "slippery": the frictionless plane of
# section 2.2.2 (the tarsus slides, the stance flexion is unloaded).  "tread_plate": a passive plate on
# two horizontal slide joints that the tarsus grips (Coulomb friction), with the inertia (mass) and
# bearing friction (viscous damping) of a light tread-band / treadwheel (section 2.2.2 compares the
# setting with tread-band experiments; Graham and Cruse 1981, Gruhn et al. 2006), so that the stance
# flexion and retraction move a load.  The thesis prints no tread-band parameters.
ground:
  model: tread_plate
  mass_kg: 0.002            # 2 g
  damping_mN_s_mm: 0.02     # bearing friction; time constant mass/damping = 0.1 s
  friction: 1.0             # tarsus-plate Coulomb friction
  half_size_mm: 5000.0      # the plate is wide enough for the whole run's belt travel
  thickness_mm: 1.0
  # directions the plate slides in (body x = along the body axis, y = lateral): [x, y] is a plate that
  # loads any horizontal tarsus motion; [x] a tread-band running along the body (forward walking), [y]
  # one running across it
  slide_axes: [x, y]

# Per-condition overrides (applied after the keys above, before config's `model:`).
condition_overrides:
  # front leg (issue 14; docs/stepping.md "Front leg"): the thesis's own frictionless ground (section 2.2.2),
  # GC by collision, the trunk on the holder, no fCO low-pass, and front-leg muscles from a random search over
  # all 16 free front-leg parameters (benchmarks/front_leg_search.py --ground slippery --draws 1500 --seed 5,
  # draw 856, rounded to two digits).  On the loaded tread-plate no draw of 1500 takes the Table 2.10 loop;
  # on this ground 4 do, and of those the one kept has the widest +-30 % box (100 %, 66 points) and tolerates the
  # thesis's 5 % angle / 50 % activation noise (checked again on seeds 21-23, which the choice did not see).
  # The stance's RDE phase is a sliding mode on v_AR (RDF <-> RDE every 1-3 ms), which the macro conformity
  # reads as one RDE visit; strict conformity is 0.  v_AR 230 deg/s is the front leg's (not printed).
  front_forward:
    ground: {model: slippery}
    ground_contact_signal: collision
    contact: {solref: [0.02, 1.0]}
    fco_velocity_tau_s: 0.0
    trunk: {held: true}
    ar_flexion_velocity_deg_s: 230.0
    leg_overrides:
      front:
        fmax_scale: {flx: 1.05, ext: 0.27, dep: 4.9, lev: 2.0, pro: 1.4, ret: 1.2}
        muscle: {alpha: {fmax: 1150.0, vmax: 9.4, k_l: 1.8}, gamma: {vmax: 14.0, k_l: 2.6}}
        passive: {alpha: {stiffness_mN_mm_rad: 170.0}}
        armature_kg_mm2: {gamma: 0.5}
  # hind leg (issue 14): on the tread-plate like the middle legs, trunk on the holder (see trunk.held)
  hind_forward:
    trunk: {held: true}

# Spectrum of the robustness noise (section 2.4.3.1 prints none; docs/stepping.md "Noise sampling"): the
# correlation time (s) of the relative sensed-angle and activation noise.  0 = white, redrawn at every control
# update (the default), whose effect grows as the update interval shrinks; > 0 = an Ornstein-Uhlenbeck process
# of that correlation time, the same at every update interval (insectmodel.stepping.noise_sampling compares them).
angle_noise_correlation_s: 0.0
activation_noise_correlation_s: 0.0
