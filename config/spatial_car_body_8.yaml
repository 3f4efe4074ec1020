# A car body on eight telescopic links, two per corner to fixed wheel points (the
# multi-damper idea in roll and pitch): at each corner a strut (spring and tunable damper,
# 0.5 m, nearly vertical) and a horizontal link (spring and tunable damper) from the wheel
# point inward and along the body, so that the two dampers' lines cross at the wheel
# point and their settings move the body's instant axis.  1400 kg, roll/pitch/yaw inertia
# 500/2200/2500 kg m^2, G 0.55 m above the wheel centres' plane; the springs' preloads
# hold the file's pose (auto: the struts carry the weight, the horizontal links none).
# Statically stable: the potential's Hessian at the pose is positive definite
# (study general3d reports its eigenvalues; test_spatial_model checks it).
name: spatial_car_body_8
gravity: [0.0, 0.0, -9.81]
body:
  mass: 1400.0
  inertia: [500.0, 2200.0, 2500.0]
  centre_of_mass: [0.0, 0.0, 0.55]
points:
  FL_s:  {body: body, at: [1.3, 0.75, 0.45]}
  FL_sw: {body: ground, at: [1.3, 0.7875, -0.05]}
  FL_l:  {body: body, at: [1.04, 0.4125, 0.30]}
  FL_lw: {body: ground, at: [1.3, 0.7875, 0.30]}
  FR_s:  {body: body, at: [1.3, -0.75, 0.45]}
  FR_sw: {body: ground, at: [1.3, -0.7875, -0.05]}
  FR_l:  {body: body, at: [1.04, -0.4125, 0.30]}
  FR_lw: {body: ground, at: [1.3, -0.7875, 0.30]}
  RL_s:  {body: body, at: [-1.3, 0.75, 0.45]}
  RL_sw: {body: ground, at: [-1.3, 0.7875, -0.05]}
  RL_l:  {body: body, at: [-1.04, 0.4125, 0.30]}
  RL_lw: {body: ground, at: [-1.3, 0.7875, 0.30]}
  RR_s:  {body: body, at: [-1.3, -0.75, 0.45]}
  RR_sw: {body: ground, at: [-1.3, -0.7875, -0.05]}
  RR_l:  {body: body, at: [-1.04, -0.4125, 0.30]}
  RR_lw: {body: ground, at: [-1.3, -0.7875, 0.30]}
springs:
  - {name: k_FL, between: [FL_s, FL_sw], stiffness: 3.0e+4, preload: auto}
  - {name: kl_FL, between: [FL_l, FL_lw], stiffness: 4.0e+4, preload: auto}
  - {name: k_FR, between: [FR_s, FR_sw], stiffness: 3.0e+4, preload: auto}
  - {name: kl_FR, between: [FR_l, FR_lw], stiffness: 4.0e+4, preload: auto}
  - {name: k_RL, between: [RL_s, RL_sw], stiffness: 3.0e+4, preload: auto}
  - {name: kl_RL, between: [RL_l, RL_lw], stiffness: 4.0e+4, preload: auto}
  - {name: k_RR, between: [RR_s, RR_sw], stiffness: 3.0e+4, preload: auto}
  - {name: kl_RR, between: [RR_l, RR_lw], stiffness: 4.0e+4, preload: auto}
dampers:
  - {name: u_FL, between: [FL_s, FL_sw], nominal: 3000.0, bounds: [500.0, 3.0e+4]}
  - {name: ul_FL, between: [FL_l, FL_lw], nominal: 1500.0, bounds: [200.0, 3.0e+4]}
  - {name: u_FR, between: [FR_s, FR_sw], nominal: 3000.0, bounds: [500.0, 3.0e+4]}
  - {name: ul_FR, between: [FR_l, FR_lw], nominal: 1500.0, bounds: [200.0, 3.0e+4]}
  - {name: u_RL, between: [RL_s, RL_sw], nominal: 3000.0, bounds: [500.0, 3.0e+4]}
  - {name: ul_RL, between: [RL_l, RL_lw], nominal: 1500.0, bounds: [200.0, 3.0e+4]}
  - {name: u_RR, between: [RR_s, RR_sw], nominal: 3000.0, bounds: [500.0, 3.0e+4]}
  - {name: ul_RR, between: [RR_l, RR_lw], nominal: 1500.0, bounds: [200.0, 3.0e+4]}
