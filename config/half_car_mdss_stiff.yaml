# Half car MDSS (paper §4.1.2) made statically stable: half_car_mdss.yaml with a spring in
# parallel with each of the four tunable dampers, free at its static length (preload 0, so
# the static equilibrium and the main springs' preloads are those of half_car_mdss), of
# stiffness 1.5 k*.  k* = 36352.9 N/m is the smallest such stiffness that makes every
# eigenvalue of the reduced potential Hessian positive:
#   python -m polode_ros.study stability half_car_mdss --json   (k_star)
# Without them the MDSS with all four dampers free is a saddle (docs/engine.md, "Physics worth
# knowing"); with them the paper's four-damper idea is judged on a plant that can stand.
# Otherwise: half car with multi-damper suspensions (MDSS), Fig. 18; data of §4.2.1.
# Coordinates: x lateral, y up, road at y = 0; lengths in m, masses in kg, inertias in kg m^2.
# Every body starts at angle 0 in the geometry below, which is the static equilibrium.
name: half_car_mdss_stiff
gravity: [0.0, -9.81]
diagnostics_body: vehicle
bodies:
  vehicle:                       # car body, mass M_V, J_VG about G
    joint: free
    coordinates: [x_G, y_G, phi]
    mass: 878.76
    inertia: 247.0
    centre_of_mass: [0.0, 0.718]
  tire_L:                        # tire-wheel assembly hinged at its contact point W_L (eq. 63)
    joint: hinge
    coordinates: [chi]
    hinge: [-0.91, 0.0]
    mass: 42.27
    inertia: 1.86                # J_TC about C_L; the engine adds m_T r_T^2 about W_L
    centre_of_mass: [-0.91, 0.35]
  tire_R:
    joint: hinge
    coordinates: [psi]
    hinge: [0.91, 0.0]
    mass: 42.27
    inertia: 1.86
    centre_of_mass: [0.91, 0.35]
points:
  G:   {body: vehicle, at: [0.0, 0.718]}
  M_L: {body: vehicle, at: [-0.43, 0.718]}
  M_R: {body: vehicle, at: [0.43, 0.718]}
  O_L: {body: vehicle, at: [-0.365, 0.26]}
  O_R: {body: vehicle, at: [0.365, 0.26]}
  Q_L: {body: vehicle, at: [-0.75, 0.8]}
  Q_R: {body: vehicle, at: [0.75, 0.8]}
  # B_L, B_R: spring/damper top mounts; NOT given in the paper.  Chosen at (-/+0.48, 1.00):
  # the strut B-P is then inclined 22 deg inwards, and its roll motion ratio equals that of
  # the MDSS upper damper Q-N, so the DASS and the MDSS with its lower dampers locked have
  # the same damped roll frequency at c0, as the paper states (§4.2.1).  No mount gives much
  # more than 0.8 Hz with the paper's data; see half_car_dass.yaml.
  B_L: {body: vehicle, at: [-0.48, 1.00]}
  B_R: {body: vehicle, at: [0.48, 1.00]}
  N_L: {body: tire_L, at: [-0.787, 0.5]}
  P_L: {body: tire_L, at: [-0.787, 0.25]}
  N_R: {body: tire_R, at: [0.787, 0.5]}
  P_R: {body: tire_R, at: [0.787, 0.25]}
links:                           # rigid lower arms only: Gamma_3, Gamma_4 of eq. 42
  - {name: OP_L, between: [O_L, P_L]}
  - {name: OP_R, between: [O_R, P_R]}
springs:                         # k_S, same place as in the DASS; preload: the value with
  - name: spring_L               # which they hold this geometry in static equilibrium
    between: [B_L, P_L]
    stiffness: 38404.0
    preload: auto
  - name: spring_R
    between: [B_R, P_R]
    stiffness: 38404.0
    preload: auto
  # 1.5 k* = 1.5 x 36352.9 N/m, in parallel with the dampers (same end points), unloaded
  - {name: spring_L1, between: [M_L, N_L], stiffness: 54529.4, preload: 0.0}
  - {name: spring_R1, between: [M_R, N_R], stiffness: 54529.4, preload: 0.0}
  - {name: spring_L2, between: [Q_L, N_L], stiffness: 54529.4, preload: 0.0}
  - {name: spring_R2, between: [Q_R, N_R], stiffness: 54529.4, preload: 0.0}
dampers:                         # LTDs replace the upper arms M-N; UTDs Q-N (eq. 80)
  - {name: u_L1, between: [M_L, N_L], nominal: 3593.0, bounds: [1000.0, 50000.0]}
  - {name: u_R1, between: [M_R, N_R], nominal: 3593.0, bounds: [1000.0, 50000.0]}
  - {name: u_L2, between: [Q_L, N_L], nominal: 3593.0, bounds: [1000.0, 50000.0]}
  - {name: u_R2, between: [Q_R, N_R], nominal: 3593.0, bounds: [1000.0, 50000.0]}
forces:
  - {name: F, point: G, direction: [1.0, 0.0]}    # lateral force F(t) at G (eq. 62)
independent: [x_G, y_G, phi]     # eq. 83: x = [x_G, y_G, phi, rates]
# Physical range: a wheel tilted beyond 0.6 rad or a body rolled beyond 0.5 rad has left
# the suspension's working range (the model has no tire or bump-stop contact); a run that
# gets there stops and says so.
limits:
  phi: [-0.5, 0.5]
  chi: [-0.6, 0.6]
  psi: [-0.6, 0.6]
