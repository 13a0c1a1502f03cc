# The paper's cyclic pick-and-place task (Kleff et al., ICRA 2021, Sec. V, eq. 12-16) on the Franka Panda
# (robot/panda: the fingers locked; EE panda_hand_tcp). The keys are those of robot/tasks/pick_place.yaml
# (see its header); what differs from the iiwa's file: the robot, its joints, the start pose, the targets,
# the per-joint gains and bounds, the hold damping and the plant (ideal only).
# Every key of the sections task, initial_state, ocp, mpc and open_loop is required; tsid, guard, sim
# and push are optional. Units: m, rad, s, N, Nm. The controller's sections are loaded by
# control/task_config.cpp, the task section by task/src/task_reader.cpp, the simulated robot's (sim,
# push) by apps/shell/src/program_task.cpp (strict: unknown keys and out-of-range values are errors
# naming the key).
robot: panda             # iiwa-sim --robot panda --config robot/tasks/panda_pick_place.yaml
joint_names: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
duration_s: 10.0
control_period: 0.001    # s: the one control period (1 kHz): MPC tick, command guard, simulated robot

task:
  kind: pick_place       # task/pick_place.hpp (reach: task/reach.hpp)
  # Two targets 0.30 m apart in front of the start pose (end effector at (0.307, 0.000, 0.487) m for the q
  # below), 0.43 m from the shoulder (joint 2's axis at z = 0.333 m; the task check allows 0.47 m, 95 % of
  # the 0.497 m from the shoulder to the EE at q = 0).
  target_a: [0.40, -0.15, 0.40]
  target_b: [0.40, 0.15, 0.40]
  cycle_period: 2.0      # Tc: a at the end of [0, 1) s, b at the end of [1, 2) s, ...
  alpha: 40.0            # h(s) = exp(alpha (s - beta)), s = time since the half cycle started
  beta: 0.85             # s
  epsilon: 0.02          # end-effector velocity weight = epsilon w(t)
  weight_scale: 1000.0   # as the iiwa's

initial_state:           # Franka's "ready" pose
  q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  v: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]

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
    max_torque: [3.0, 3.0, 3.0, 3.0, 0.5, 0.5, 0.5]  # N m per joint, the estimate's bound (~4 % of 87 / 12 N m)

open_loop:               # joint PD of the open-loop MPC (eq. 17): + Kp (q1* - q^) + Kd (v1* - v^)
  kp: [200.0, 200.0, 100.0, 100.0, 20.0, 20.0, 10.0]   # the wrist (12 N m joints) softer than the iiwa's
  kd: [20.0, 20.0, 10.0, 10.0, 2.0, 2.0, 1.0]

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
  hold_damping: 1.0      # Nm s/rad, the damped hold -D v after a trip or a controller fallback: D dt / I stays
                         # 0.15 on joint 7 (I = 6.7e-3 kg m^2, no armature; 5 would give 0.75)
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

plant:                   # the simulated arm (sim/plant.hpp): the Panda has the ideal preset only (the model itself)
  preset: ideal
