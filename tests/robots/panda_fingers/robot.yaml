# The Panda with its fingers moving (tests/dynamics/test_mimic.cpp): panda_finger_joint2 is a <mimic> of
# panda_finger_joint1 in the URDF (robot/panda/panda.urdf, unedited), on another branch of the hand:
# nine moving joints, eight coordinates. Its Pinocchio reference is panda_fingers_pinocchio.json.
name: panda_fingers
urdf: ../../../robot/panda/panda.urdf
base_link: panda_link0
ee_frame: panda_hand_tcp
gravity: [0.0, 0.0, -9.81]
armature: 0.0
