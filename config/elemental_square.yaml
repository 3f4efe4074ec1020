# The paper's §2.2 elemental example (Fig. 1, 2): a square body B of side 2l restrained by
# two springs k, one rigid link and two telescopic links with tunable dampers c1, c2.
# The paper gives no drawing data; this geometry reproduces its eq. 3-7 exactly:
# - the rigid link lies on the diagonal through the corner C = IC_1 and the centre G;
# - damper c1 also ends at C: with c1 locked, C is pinned (two bars meet there) and the
#   square rotates about IC_1 = C, |C - G| = sqrt(2) l, J_b^1 = J_G + 2 m l^2 (eq. 3-5);
# - damper c2 lies on the other diagonal: with c2 locked, the link and c2 lines meet at
#   IC_2 = G (eq. 6, 7);
# - the springs are horizontal at the midpoints of the top and bottom sides (distance l
#   from G): about C the top one stretches 2 l theta and the bottom one not at all
#   (potential 1/2 k (2 l theta)^2, eq. 3); about G each stretches l theta (2 k l^2, eq. 6).
# No gravity (the mechanism lies in a horizontal plane) and no spring preload, as in eq. 3.
# m = 1 kg, l = 0.5 m, k = 100 N/m: eq. 5 gives sqrt(150) = 12.247 rad/s (1.949 Hz), eq. 7
# sqrt(300) = 17.321 rad/s (2.757 Hz).  Computed by `study elemental`, never written here.
name: elemental_square
gravity: [0.0, 0.0]
diagnostics_body: square
bodies:
  square:
    joint: free
    coordinates: [x_G, y_G, phi]
    mass: 1.0
    inertia: 0.16666666666666666    # J_G = 2/3 m l^2 for a square of side 2l
    centre_of_mass: [0.0, 0.0]
points:
  G:        {body: square, at: [0.0, 0.0]}
  C:        {body: square, at: [-0.5, -0.5]}    # corner, IC_1
  D:        {body: square, at: [-0.5, 0.5]}     # corner on the other diagonal
  S_top:    {body: square, at: [0.0, 0.5]}
  S_bottom: {body: square, at: [0.0, -0.5]}
  link_0:   {body: ground, at: [-1.0, -1.0]}    # on the diagonal through C and G
  c1_0:     {body: ground, at: [-0.5, -1.2]}    # c1 vertical below C
  c2_0:     {body: ground, at: [-1.0, 1.0]}     # on the diagonal through D and G
  top_0:    {body: ground, at: [1.0, 0.5]}
  bottom_0: {body: ground, at: [1.0, -0.5]}
links:
  - {name: link, between: [C, link_0]}
springs:
  - {name: k_top, between: [S_top, top_0], stiffness: 100.0}
  - {name: k_bottom, between: [S_bottom, bottom_0], stiffness: 100.0}
dampers:
  - {name: c1, between: [C, c1_0], nominal: 1.0, bounds: [0.0, 1.0e8]}
  - {name: c2, between: [D, c2_0], nominal: 1.0, bounds: [0.0, 1.0e8]}
independent: [x_G, phi]
