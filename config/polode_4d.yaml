# The paper's §3 (Fig. 4): a rectangular body (m = 1 kg, a = 0.75 m along x, b = 0.5 m along
# y, G at its centre) restrained by four telescopic links with tunable dampers, loaded by a
# force of constant magnitude at G pulling towards the origin (Fig. 7).  The paper gives no
# drawing data; this layout is chosen and recorded here:
# - the body starts where the reference pendulum (config/study_polode.yaml) hangs at rest:
#   G = (0, 1.0), directly below the pivot P = (0, 1.5), phi = 0;
# - s1, s2 run from the top corners through P to ground pivots beyond it (they cross at P):
#   locking both pins the body about P at the start, the emulated pendulum; as the body
#   swings their lines leave P, so no fixed pair keeps IC = P;
# - s3, s4 run horizontally outwards from the bottom corners (sway).
# The central pull is modelled exactly as a zero-stiffness spring from G to the origin with
# tension F (preload -F: compression positive), so it enters the Jacobians and the energy.
# Horizontal plane: no gravity.  Damping bounds [0.01, 1000] N s/m (the upper one makes a
# damper nearly rigid for a 1 kg body: m / c = 1 ms).
name: polode_4d
gravity: [0.0, 0.0]
diagnostics_body: body
bodies:
  body:
    joint: free
    coordinates: [x_G, y_G, phi]
    mass: 1.0
    inertia: 0.06770833333333333      # m (a^2 + b^2) / 12
    centre_of_mass: [0.0, 1.0]
points:
  G:      {body: body, at: [0.0, 1.0]}
  TL:     {body: body, at: [-0.375, 1.25]}
  TR:     {body: body, at: [0.375, 1.25]}
  BL:     {body: body, at: [-0.375, 0.75]}
  BR:     {body: body, at: [0.375, 0.75]}
  O:      {body: ground, at: [0.0, 0.0]}
  s1_0:   {body: ground, at: [0.375, 1.75]}       # TL -> through P
  s2_0:   {body: ground, at: [-0.375, 1.75]}      # TR -> through P
  s3_0:   {body: ground, at: [-0.875, 0.75]}
  s4_0:   {body: ground, at: [0.875, 0.75]}
springs:
  - {name: pull, between: [G, O], stiffness: 0.0, preload: -4.0}   # F = 4 N towards O
dampers:
  - {name: u_1, between: [TL, s1_0], nominal: 1.0, bounds: [0.01, 1000.0]}
  - {name: u_2, between: [TR, s2_0], nominal: 1.0, bounds: [0.01, 1000.0]}
  - {name: u_3, between: [BL, s3_0], nominal: 1.0, bounds: [0.01, 1000.0]}
  - {name: u_4, between: [BR, s4_0], nominal: 1.0, bounds: [0.01, 1000.0]}
independent: [x_G, y_G, phi]
