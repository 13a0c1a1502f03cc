# The paper's cyclic pick-and-place task (Kleff et al., ICRA 2021, Sec. V, eq. 12-16) on the Universal
# Robots UR5 (robot/ur5: six joints, EE tool0). The keys are those of robot/tasks/pick_place.yaml (see its
# header); what differs from the iiwa's file: the robot, its six joints (every per-joint list has six
# entries), the start pose, the targets, the per-joint gains and bounds, the hold damping and the plant
# (ideal only). The closed loop is the 6-joint instantiation of the controllers (iiwa-sim picks it from
# the robot's joint count).
# Every key of the sections task, initial_state, ocp, mpc and open_loop is required; tsid, guard, sim
# and push are optional. Units: m, rad, s, N, Nm. The controller's sections are loaded by
# control/task_config.cpp, the task section by task/src/task_reader.cpp, the simulated robot's (sim,
# push) by apps/shell/src/program_task.cpp (strict: unknown keys and out-of-range values are errors
# naming the key).
robot: ur5               # iiwa-sim --robot ur5 --config robot/tasks/ur5_pick_place.yaml
joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
duration_s: 10.0
control_period: 0.001    # s: the one control period (1 kHz): MPC tick, command guard, simulated robot

task:
  kind: pick_place       # task/pick_place.hpp (reach: task/reach.hpp)
  # Two targets 0.30 m apart in front of the start pose (end effector at (0.487, 0.109, 0.432) m for the q
  # below, the tool pointing down), 0.55 m from the shoulder (joint 2's origin at (0, 0.136, 0.089) m; the
  # task check allows 0.78 m, 95 % of the 0.825 m from the shoulder to the EE at q = 0).
  target_a: [0.50, -0.05, 0.35]
  target_b: [0.50, 0.25, 0.35]
  cycle_period: 2.0      # Tc: a at the end of [0, 1) s, b at the end of [1, 2) s, ...
  alpha: 40.0            # h(s) = exp(alpha (s - beta)), s = time since the half cycle started
  beta: 0.85             # s
  epsilon: 0.02          # end-effector velocity weight = epsilon w(t)
  weight_scale: 1000.0   # as the iiwa's

initial_state:           # elbow up, the upper arm vertical, the tool pointing down
  q: [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0]
  v: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

ocp:
  horizon: 30            # N
  node_dt: 0.03          # delta (s)
  state_weight: 1.0
  q_weight: 1.0e-2       # Q (positions), regularisation toward initial_state.q
  v_weight: 1.0e-1       # Q (velocities), toward zero
  control_weight: 1.0e-2 # R, on u - g(q)
  limits_weight: 50.0    # B, quadratic barrier on the URDF position and velocity limits
  velocity_barrier_fraction: 0.9  # the barrier's velocity box, a fraction of the URDF limit (default 1):
                         # KUKA's safety controller stops the arm at the limit, and after a commanding
                         # interruption the MPC catching up with the task reached 1.004 x with the box at 1

mpc:
  iterations: 1          # FDDP iterations per tick
  iteration_cutoff_us: 0 # the tick's compute budget from the measurement on (0 = none): past it the
                         # preparation is cut between nodes and the best available policy is used
  gravity_at: predicted  # predicted: tau_cmd = u0 - g(q1*) (eq. 18); measured: - g(q^)
  warm_start: interpolate  # interpolate (linearisation shifted with the node grid) | exact (recomputed)
  # Nodes the accepted rollout re-linearises exactly per tick (round robin; node 0 always), -1 = all;
  # the others keep their interpolated A, B (inexact Newton; f(x,u), gaps and costs stay exact).
  # Only allowed with line_search: armijo: with full steps and the fractional shift the closed loop
  # diverged with 10 of 30 nodes refreshed per tick (after 60 ms; 15 and 20 of 30 held, and 10 of 30
  # held with whole-node shifts): too little margin for a default, so every node is re-linearised.
  relinearise_nodes: -1
  # full_step: accept the full FDDP step every tick (real-time iteration; exactly one backward and one
  # forward pass per tick); armijo: Crocoddyl's line search, which rejects most steps that close the x0
  # gap (the cost rises while the gap closes) and then replays the warm start's policy: 5 % of the ticks
  # ran all 10 trials (p99.9 426 us instead of 197 us) for the same closed-loop cost.
  line_search: full_step
  # Offset-free MPC (control/disturbance_observer.hpp): a joint-torque disturbance estimate from the
  # one-step prediction error (a discrete momentum observer), subtracted from the command. Off: the
  # command is the nominal MPC's, bit for bit. On (--disturbance-observer on): the torque the model
  # lacks (friction, inertia and gravity-model error) is estimated and compensated.
  disturbance_observer:
    enabled: false       # true | false
    bandwidth: 20.0      # K, rad/s: the estimate follows a step with time constant 1/K (50 ms)
    delay_ticks: 1       # ticks a command waits before the arm applies it (FRI: 1; 0: over the next tick)
    max_torque: [5.0, 5.0, 5.0, 1.0, 1.0, 1.0]  # N m per joint, the estimate's bound (~3.5 % of 150 / 28 N m)

open_loop:               # joint PD of the open-loop MPC (eq. 17): + Kp (q1* - q^) + Kd (v1* - v^)
  kp: [300.0, 300.0, 200.0, 20.0, 20.0, 10.0]   # the wrist (28 N m joints) softer than the arm (150 N m)
  kd: [30.0, 30.0, 20.0, 2.0, 2.0, 1.0]

tsid:                    # baseline (Appendix eq. 19)
  kp_task: 100.0
  kd_task: 20.0
  w_task: 1.0
  kp_post: 10.0
  kd_post: 6.0
  w_post: 1.0e-2
  w_tau: 1.0e-4

guard:                   # the command guard between the controller and the robot (safety/command_guard.hpp)
  # torque_limit: [...]  # optional, N m per joint, tighter than the URDF effort limits (default: the URDF's)
  torque_rate_limit: 2.0e4 # N m/s per joint on the sent torque (20 N m per 1 ms cycle)
  position_margin: 0.05  # rad a measured joint may be beyond its URDF position limit before the guard trips
  velocity_factor: 1.5   # a measured |v| above 1.5 x the URDF velocity limit trips
  hold_damping: 2.0      # Nm s/rad, the damped hold -D v after a trip or a controller fallback: D dt / I stays
                         # 0.12 on joint 6 (I = 1.7e-2 kg m^2, wrist 3, no armature; robot/src/registry.cpp)
  min_hold_cycles: 10    # a trip holds at least this many cycles

sim:                     # the simulated robot (apps/shell/src/program_task.cpp); it steps once per control period
  substeps: 10           # 10 kHz RK4 at 1 kHz
  integrator: rk4
  position_noise: 0.0
  encoder_resolution: 0.0
  velocity_cutoff_hz: 0.0
  velocity_noise: 0.0
  command_delay_ticks: 0
  seed: 1

plant:                   # the simulated arm (sim/plant.hpp): the UR5 has the ideal preset only (the model itself)
  preset: ideal
