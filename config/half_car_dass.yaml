# Half car with double-arm suspensions (DASS), paper §4.1.1, Fig. 17; data of §4.2.1.
# Coordinates: x lateral, y up, road at y = 0; lengths in m, masses in kg, inertias in kg m^2.
# Every body starts at angle 0 in the geometry below, which is the static equilibrium.
name: half_car_dass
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
  # B_L, B_R: spring/damper top mounts; NOT given in the paper.  Chosen at (-/+0.48, 1.00):
  # the strut B-P is then inclined 22 deg inwards, and its roll motion ratio equals that of
  # the MDSS upper damper Q-N, so the DASS and the MDSS with its lower dampers locked have
  # the same damped roll frequency at c0, as the paper states (§4.2.1).  No mount gives much
  # more than 0.8 Hz with the paper's data (a grid search over x in [0.3, 0.85] m,
  # y in [0.6, 1.3] m found at most 0.79 Hz damped); the damped roll frequency is computed
  # by `study analyze`, never written here.
  B_L: {body: vehicle, at: [-0.48, 1.00]}
  B_R: {body: vehicle, at: [0.48, 1.00]}
  N_L: {body: tire_L, at: [-0.787, 0.5]}
  P_L: {body: tire_L, at: [-0.787, 0.25]}
  N_R: {body: tire_R, at: [0.787, 0.5]}
  P_R: {body: tire_R, at: [0.787, 0.25]}
links:                           # rigid arms, constraints Gamma_1..4 of eq. 42
  - {name: MN_L, between: [M_L, N_L]}
  - {name: MN_R, between: [M_R, N_R]}
  - {name: OP_L, between: [O_L, P_L]}
  - {name: OP_R, between: [O_R, P_R]}
springs:                         # k_S; the preload is the MDSS one (DESIGN §4): the rigid
  - name: spring_L               # arms hold the DASS at any preload, so it cannot fix it
    between: [B_L, P_L]
    stiffness: 38404.0
    preload: {from: half_car_mdss.yaml}
  - name: spring_R
    between: [B_R, P_R]
    stiffness: 38404.0
    preload: {from: half_car_mdss.yaml}
dampers:                         # coaxial with the springs; c0 nominal, [1, 50] kN s/m
  - {name: u_L, between: [B_L, P_L], nominal: 3593.0, bounds: [1000.0, 50000.0]}
  - {name: u_R, between: [B_R, P_R], nominal: 3593.0, bounds: [1000.0, 50000.0]}
bump_stops:                      # jounce bumpers on the struts, 9 cm of compression free
  - {name: bump_L, between: [B_L, P_L], travel: 0.09, stiffness: 5.0e+4, progression: 5.0e+8}
  - {name: bump_R, between: [B_R, P_R], travel: 0.09, stiffness: 5.0e+4, progression: 5.0e+8}
forces:
  - {name: F, point: G, direction: [1.0, 0.0]}    # lateral force F(t) at G (eq. 62)
independent: [phi]               # eq. 82: x = [phi, phi_dot]
# Physical range: a wheel tilted beyond 0.6 rad or a body rolled beyond 0.5 rad has left
# the suspension's working range (the model has no tire contact); a run that gets there
# stops and says so.
limits:
  phi: [-0.5, 0.5]
  chi: [-0.6, 0.6]
  psi: [-0.6, 0.6]
