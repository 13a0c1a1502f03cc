# Robot parameters a URDF cannot carry. Read by the code generator (codegen/).
name: iiwa14              # C++ namespace of the generated code
urdf: iiwa14.urdf         # relative to this file
ee_frame: contact         # end-effector frame (a link name; fixed links become frames)
gravity: [0.0, 0.0, -9.81] # world-frame gravity acceleration, m/s^2 (z up)
armature: 0.1             # rotor inertia added to diag(M), kg m^2: a scalar or one value per joint
