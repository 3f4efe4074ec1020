# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The paper's general 3D method (§2.3): one rigid body on N telescopic links.

The body has 6 degrees of freedom (G and an attitude quaternion, integrated on SO(3)); each
link joins a fixed anchor to a body point and carries an element law of
:mod:`polode_ros.mechanics.elements` (spring, tunable damper, lagged or MR damper: the same
law modules as the planar engine), or is rigid.  The link lengths s_j are the paper's
sliding variables: eq. 8/11 hold by construction (s_j is the anchor-to-point distance,
its rate w_j^T nu, eq. 31), and the rigid links' constraints are solved exactly with their
multipliers.
"""
