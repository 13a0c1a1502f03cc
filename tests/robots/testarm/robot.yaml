name: testarm
urdf: testarm.urdf
ee_frame: tip
gravity: [0.5, -0.3, -9.6]
armature: [0.01, 0.2, 0.0, 0.05]
