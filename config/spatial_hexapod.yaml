# A body on six tunable telescopic dampers and three springs (the paper's Fig. 3): a
# 60 kg platform 0.9 m above the ground, its six dampers in the pattern of a Stewart
# platform (base anchors on a 1 m circle, platform points on a 0.5 m circle, each pair
# 120 degrees apart crossing), and it hangs from three inclined springs to anchors above
# it that carry its weight (preload auto: tensions); hanging, it stands stably (a
# platform on three compression springs would not: their preloads soften it in roll,
# pitch and yaw); m g = 588.6 N.
name: spatial_hexapod
gravity: [0.0, 0.0, -9.81]
body:
  mass: 60.0
  inertia: [4.0, 4.0, 6.0]
  centre_of_mass: [0.0, 0.0, 0.9]
points:
  P1: {body: body, at: [0.5, 0.0, 0.8]}
  P2: {body: body, at: [-0.25, 0.4330127, 0.8]}
  P3: {body: body, at: [-0.25, -0.4330127, 0.8]}
  B1: {body: ground, at: [0.8660254, 0.5, 0.0]}
  B2: {body: ground, at: [0.8660254, -0.5, 0.0]}
  B3: {body: ground, at: [-0.8660254, 0.5, 0.0]}
  B4: {body: ground, at: [0.0, 1.0, 0.0]}
  B5: {body: ground, at: [0.0, -1.0, 0.0]}
  B6: {body: ground, at: [-0.8660254, -0.5, 0.0]}
  S1: {body: body, at: [0.3, 0.0, 1.0]}
  S2: {body: body, at: [-0.15, 0.2598076, 1.0]}
  S3: {body: body, at: [-0.15, -0.2598076, 1.0]}
  G1: {body: ground, at: [0.9, 0.0, 1.8]}
  G2: {body: ground, at: [-0.45, 0.7794229, 1.8]}
  G3: {body: ground, at: [-0.45, -0.7794229, 1.8]}
springs:
  - {name: k1, between: [S1, G1], stiffness: 4.0e+4, preload: auto}
  - {name: k2, between: [S2, G2], stiffness: 4.0e+4, preload: auto}
  - {name: k3, between: [S3, G3], stiffness: 4.0e+4, preload: auto}
dampers:
  - {name: c1, between: [P1, B1], nominal: 800.0, bounds: [100.0, 2.0e+4]}
  - {name: c2, between: [P1, B2], nominal: 800.0, bounds: [100.0, 2.0e+4]}
  - {name: c3, between: [P2, B3], nominal: 800.0, bounds: [100.0, 2.0e+4]}
  - {name: c4, between: [P2, B4], nominal: 800.0, bounds: [100.0, 2.0e+4]}
  - {name: c5, between: [P3, B5], nominal: 800.0, bounds: [100.0, 2.0e+4]}
  - {name: c6, between: [P3, B6], nominal: 800.0, bounds: [100.0, 2.0e+4]}
