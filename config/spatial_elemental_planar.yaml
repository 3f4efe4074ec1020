# The §2.2 elemental example (config/elemental_square.yaml) embedded in 3D: the square of
# side 2l in the plane z = 0, its springs, rigid link and dampers c1, c2 in that plane;
# three rigid links normal to it (1e6 m long, to anchors far below) hold the out-of-plane
# motion (z_G, roll and pitch) to first order: a point that moves 1 cm in the plane rises
# 5e-11 m.  m = 1 kg, l = 0.5 m, k = 100 N/m, no gravity (a horizontal plane).
name: spatial_elemental_planar
gravity: [0.0, 0.0, 0.0]
body:
  mass: 1.0
  inertia: [0.16666666666666666, 0.16666666666666666, 0.16666666666666666]   # J_G = 2/3 m l^2
  centre_of_mass: [0.0, 0.0, 0.0]
points:
  C:        {body: body, at: [-0.5, -0.5, 0.0]}
  D:        {body: body, at: [-0.5, 0.5, 0.0]}
  S_top:    {body: body, at: [0.0, 0.5, 0.0]}
  S_bottom: {body: body, at: [0.0, -0.5, 0.0]}
  Z1:       {body: body, at: [0.5, 0.5, 0.0]}
  Z2:       {body: body, at: [-0.5, 0.5, 0.0]}
  Z3:       {body: body, at: [0.5, -0.5, 0.0]}
  link_0:   {body: ground, at: [-1.0, -1.0, 0.0]}
  c1_0:     {body: ground, at: [-0.5, -1.2, 0.0]}
  c2_0:     {body: ground, at: [-1.0, 1.0, 0.0]}
  top_0:    {body: ground, at: [1.0, 0.5, 0.0]}
  bottom_0: {body: ground, at: [1.0, -0.5, 0.0]}
  z1_0:     {body: ground, at: [0.5, 0.5, -1.0e+6]}
  z2_0:     {body: ground, at: [-0.5, 0.5, -1.0e+6]}
  z3_0:     {body: ground, at: [0.5, -0.5, -1.0e+6]}
links:
  - {name: link, between: [C, link_0]}
  - {name: plane_1, between: [Z1, z1_0]}
  - {name: plane_2, between: [Z2, z2_0]}
  - {name: plane_3, between: [Z3, z3_0]}
springs:
  - {name: k_top, between: [S_top, top_0], stiffness: 100.0}
  - {name: k_bottom, between: [S_bottom, bottom_0], stiffness: 100.0}
dampers:
  - {name: c1, between: [C, c1_0], nominal: 1.0, bounds: [0.0, 1.0e+8]}
  - {name: c2, between: [D, c2_0], nominal: 1.0, bounds: [0.0, 1.0e+8]}
