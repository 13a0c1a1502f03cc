# Reach and hold on the iiwa 14: the end effector goes to one target and stays there (task/reach.hpp).
# The other sections are those of robot/tasks/pick_place.yaml (see its header for the keys); a task file
# names its task's kind, and nothing in solver/ or control/ knows which kinds exist.
robot: iiwa14           # the robot the task is for (robots/registry.hpp; default iiwa14): a program running
                         # another (--robot) refuses the file
duration_s: 10.0
control_period: 0.001    # s: the one control period (1 kHz): MPC tick, command guard, simulated robot

task:
  kind: reach            # task/reach.hpp: go to one target and hold it there
  target: [0.50, 0.10, 0.95]
  weight: 5.0e3          # end-effector position weight per s (a node of length delta gets weight * delta)
  epsilon: 0.02          # end-effector velocity weight = epsilon * the position weight
  checkpoint_period: 1.0 # s: the arrivals metric measures the end effector every second

initial_state:
  q: [0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0]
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

open_loop:               # joint PD of the open-loop MPC (eq. 17): + Kp (q1* - q^) + Kd (v1* - v^)
  kp: [200.0, 200.0, 100.0, 100.0, 50.0, 30.0, 20.0]
  kd: [20.0, 20.0, 10.0, 10.0, 5.0, 3.0, 2.0]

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
  hold_damping: 5.0      # Nm s/rad, the damped hold -D v after a trip or a controller fallback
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

plant:                   # how the simulated arm differs from the controller's model (sim/plant.hpp, sim/README.md)
  preset: ideal          # ideal: the model itself; iiwa: every effect at its documented value (--plant)
  # Each key: a value, or `preset` for the preset's (--set plant.KEY=VALUE replaces one).
  friction_viscous: preset   # N m s/rad per joint
  friction_coulomb: preset   # N m per joint
  friction_stribeck: preset  # N m per joint, static friction above Coulomb
  stribeck_velocity: preset  # rad/s
  coulomb_velocity: preset   # rad/s, width of the smoothed sign
  link_inertia_scale: preset # the true links' inertial parameters / the URDF's
  armature: preset           # kg m^2 per joint, the true rotor inertia
  kuka_gravity_scale: preset # the robot's gravity model / the URDF's
  torque_noise: preset       # N m, std dev of the reported joint torques
  torque_offset: preset      # N m per joint
  encoder_resolution: preset # rad (replaces sim.encoder_resolution)
  velocity_cutoff_hz: preset # > 0: velocity from the positions (replaces sim.velocity_cutoff_hz)
  delay_ticks: preset        # command delay, ticks (replaces sim.command_delay_ticks); at most ocp.node_dt
