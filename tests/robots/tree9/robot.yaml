# A nine-joint tree (tests/dynamics/test_tree9.cpp): the generator on more than two SIMD packs of bodies.
name: tree9
urdf: tree9.urdf
ee_frame: l_tip
gravity: [0.0, 0.0, -9.81]
armature: [0.05, 0.02, 0.02, 0.0, 0.01, 0.02, 0.02, 0.01, 0.005]
