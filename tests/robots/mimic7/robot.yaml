# An in-chain moving mimic (tests/dynamics/test_mimic.cpp): the iiwa's chain with A7 following A6
# (q7 = -0.5 q6 + 0.1), a six-coordinate model; its Pinocchio reference is mimic7_pinocchio.json.
name: mimic7
urdf: mimic7.urdf
ee_frame: contact
gravity: [0.0, 0.0, -9.81]
armature: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]   # one per coordinate: the mimic A7 has none of its own
