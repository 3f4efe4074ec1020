# Half car with double-arm suspensions (DASS) on tires: the test-track model.
# The paper's DASS (half_car_dass.yaml, §4.1.1, Fig. 17, data of §4.2.1) with the hinge at
# each contact point W replaced by a tire: the wheel is a free body (lateral, vertical and
# camber coordinates) and its contact patch carries a vertical unilateral spring-damper to
# the road under it and a lateral spring-damper to the ground.
# Coordinates: x lateral, y up, road at y = 0; lengths in m, masses in kg, inertias in kg m^2.
# Every body starts at angle 0 in the geometry below, which is the static equilibrium: the
# spring preloads and the tire loads are solved for it (auto).
#
# Tire data, for a passenger car of the paper's size (about 1 t):
# - vertical stiffness 200 kN/m per tire: Gillespie, Fundamentals of Vehicle Dynamics (SAE,
#   1992), ch. 5, passenger-car tire rates of about 1000-1300 lb/in (175-230 kN/m);
# - vertical damping 150 N s/m: a tire's own damping is small, of the order of 100-300 N s/m
#   (Wong, Theory of Ground Vehicles, 4th ed., 2008, ch. 1);
# - lateral (carcass) stiffness 150 kN/m: Pacejka, Tire and Vehicle Dynamics, 3rd ed.
#   (2012), ch. 5, lateral stiffness of a car tire at its contact patch, of the order of
#   100-200 kN/m; lateral damping 300 N s/m (chosen, small).
name: half_car_dass_tires
gravity: [0.0, -9.81]
diagnostics_body: vehicle
bodies:
  vehicle:                       # car body, mass M_V, J_VG about G
    joint: free
    coordinates: [x_G, y_G, phi]
    mass: 878.76
    inertia: 247.0
    centre_of_mass: [0.0, 0.718]
  tire_L:                        # tire-wheel assembly, free: on its tire, not hinged
    joint: free
    coordinates: [x_L, y_L, chi]
    mass: 42.27
    inertia: 1.86                # J_TC about its centre C_L
    centre_of_mass: [-0.91, 0.35]
  tire_R:
    joint: free
    coordinates: [x_R, y_R, psi]
    mass: 42.27
    inertia: 1.86
    centre_of_mass: [0.91, 0.35]
points:
  G:   {body: vehicle, at: [0.0, 0.718]}
  M_L: {body: vehicle, at: [-0.43, 0.718]}
  M_R: {body: vehicle, at: [0.43, 0.718]}
  O_L: {body: vehicle, at: [-0.365, 0.26]}
  O_R: {body: vehicle, at: [0.365, 0.26]}
  B_L: {body: vehicle, at: [-0.48, 1.00]}      # top mounts as in half_car_dass.yaml
  B_R: {body: vehicle, at: [0.48, 1.00]}
  N_L: {body: tire_L, at: [-0.787, 0.5]}
  P_L: {body: tire_L, at: [-0.787, 0.25]}
  N_R: {body: tire_R, at: [0.787, 0.5]}
  P_R: {body: tire_R, at: [0.787, 0.25]}
  seat: {body: vehicle, at: [-0.37, 0.55]}     # the driver's seat (chosen: H-point 0.37 m
                                               # left of the centreline, 0.55 m up)
  W_L: {body: tire_L, at: [-0.91, 0.0]}        # contact points
  W_R: {body: tire_R, at: [0.91, 0.0]}
  road_L: {body: ground, at: [-0.91, -1.0]}    # ground references of the tire elements
  road_R: {body: ground, at: [0.91, -1.0]}
links:                           # rigid arms, constraints Gamma_1..4 of eq. 42
  - {name: MN_L, between: [M_L, N_L]}
  - {name: MN_R, between: [M_R, N_R]}
  - {name: OP_L, between: [O_L, P_L]}
  - {name: OP_R, between: [O_R, P_R]}
springs:                         # k_S; the preload that holds this geometry (auto)
  - {name: spring_L, between: [B_L, P_L], stiffness: 38404.0, preload: auto}
  - {name: spring_R, between: [B_R, P_R], stiffness: 38404.0, preload: auto}
dampers:                         # coaxial with the springs; c0 nominal, [1, 50] kN s/m
  - {name: u_L, between: [B_L, P_L], nominal: 3593.0, bounds: [1000.0, 50000.0]}
  - {name: u_R, between: [B_R, P_R], nominal: 3593.0, bounds: [1000.0, 50000.0]}
bump_stops:                      # jounce bumpers on the struts, 9 cm of compression free
  - {name: bump_L, between: [B_L, P_L], travel: 0.09, stiffness: 5.0e+4, progression: 5.0e+8}
  - {name: bump_R, between: [B_R, P_R], travel: 0.09, stiffness: 5.0e+4, progression: 5.0e+8}
  # rebound (top-out) stops in the dampers, 8 cm of extension free: without them a strut
  # that has spent its spring's preload extends until the wheel carrier rolls over its
  # contact patch (camber beyond 0.6 rad at 9.4 cm of extension, under switched damping at
  # the roll resonance); stiffer than the jounce bumpers, as a top-out spring is
  - {name: rebound_L, between: [B_L, P_L], side: extension, travel: 0.08, stiffness: 5.0e+5,
     progression: 1.0e+10}
  - {name: rebound_R, between: [B_R, P_R], side: extension, travel: 0.08, stiffness: 5.0e+5,
     progression: 1.0e+10}
tires:                           # vertical, unilateral; the static load solved (auto)
  - {name: tire_z_L, between: [W_L, road_L], stiffness: 2.0e+5, damping: 150.0, load: auto,
     road: left}
  - {name: tire_z_R, between: [W_R, road_R], stiffness: 2.0e+5, damping: 150.0, load: auto,
     road: right}
tires_lateral:
  - {name: tire_y_L, between: [W_L, road_L], stiffness: 1.5e+5, damping: 300.0}
  - {name: tire_y_R, between: [W_R, road_R], stiffness: 1.5e+5, damping: 300.0}
forces:
  - {name: F, point: G, direction: [1.0, 0.0]}    # the paper's lateral force F(t) at G
  - {name: a_y, frame_acceleration: [1.0, 0.0]}   # a steering manoeuvre's a_y(t), m/s^2
independent: [x_G, y_G, phi, chi, psi]
limits:
  phi: [-0.5, 0.5]
  chi: [-0.6, 0.6]
  psi: [-0.6, 0.6]
