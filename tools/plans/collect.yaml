# The collection task of the paper's power experiment (section 4.2): the objectives plans of
# Table 5, sent once per target by dbhg_deliberator, and the deliberator's settings.
# `ops:` is DESIGN.md section 11's format (dbhg_plan reads it and ignores `deliberator:`).
# The model behind `deliberator:` and the source of every figure: docs/DELIBERATOR.md.
ops:
  - name: Find/Get
    state: [not-carrying]   # each collection starts empty-handed
    tasks:
      - {goal: EXPLORE, seq: 1, rank: 1, maintain: true}
      - {goal: VISUAL_TRACK_OBJECT, seq: 1, rank: 1, params: {color: yellow}}
      - {goal: GRAB_OBJECT, seq: 2, rank: 1}
  - name: Deliver
    tasks:
      - {goal: AVOID_OBSTACLE_TARGET, seq: 1, rank: 2, maintain: true}
      # lead_m: the target in the gripper (0.33 to 0.5 m ahead of the centre) is what has to reach
      # the area's centre, not the robot's centre (docs/BEHAVIORS.md, "Placing what it carries").
      - {goal: GOTO_XYT, seq: 1, rank: 1, params: {x: 5.5, y: -5.5, theta: 0.0, lead_m: 0.42}}
  - name: Drop
    state: [carrying]       # Drop follows the grab and the delivery
    tasks:
      - {goal: RELEASE_OBJECT, seq: 1, rank: 1}

deliberator:
  # Sim time after which an OP that has not completed counts as stuck. The paper's robots finish
  # both targets in about 150 s. In our power world a sonar-only search takes up to about 130 s
  # and the second (laser) search about 60 s from the delivery corner (docs/RESULTS.md), so
  # Find/Get gets 200 s before it is stuck.
  op_timeout_s: {Find/Get: 200, Deliver: 120, Drop: 30}
  ack_timeout_s: 0.5        # wall time before an OP the sequencer has not shown is resent
  max_resends: 20
  silence_timeout_s: 5      # wall time without DBHG_STATUS (or P2AT_POWER) before giving up
  start_timeout_s: 10       # wall time the predictive strategy waits for P2AT_POWER at start

  # One entry per target, in collection order. success: probability that an attempt (the whole
  # OP cycle) succeeds with each predictive option. Paper 4.2: the first target "can be traversed
  # using sonar" (1.0 with either); the second: 0.9 with the LiDAR, 0.3 with sonar.
  # duration_s: a successful cycle (half of the paper's ~150 s); failure_s: a failed one, which
  # lasts until the deliberator gives up: op_timeout_s's Find/Get above (200 s), the OP where
  # strict gets stuck. Keep the two equal (test/deliberator/test_plan.cc checks it).
  targets:
    - name: first
      success: {sonar: 1.0, laser: 1.0}
      duration_s: 75
      failure_s: 200
    - name: second
      success: {sonar: 0.3, laser: 0.9}
      duration_s: 75
      failure_s: 200

  strategies:
    # Paper 4.2 a-c. Lenient's 15 % rule is the sequencer's Resource Manager's (policy lenient).
    none:    {policy: none,    allowed: [position, odometry, sonar, laser, blobfinder, gripper, bumpers]}
    strict:  {policy: strict,  allowed: [position, odometry, sonar, blobfinder, gripper, bumpers]}
    lenient: {policy: lenient, allowed: [position, odometry, sonar, laser, blobfinder, gripper, bumpers]}
    # Paper 4.2 d: the MDP's actions. "laser" keeps the sonar too: LaserCoverageExplore declares it
    # (Table 6a's Laser cell, docs/TABLE6.md item 1). draw_w: Table 4 (sonar 0.7 W; laser 20 W plus the sonar). spudd_cost: the
    # paper's SPUDD costs (used only by objective spudd_costs; see docs/DELIBERATOR.md).
    predictive:
      options:
        sonar: {allowed: [position, odometry, sonar, blobfinder, gripper, bumpers], draw_w: 0.7, spudd_cost: 4.0}
        laser: {allowed: [position, odometry, sonar, laser, blobfinder, gripper, bumpers], draw_w: 20.7, spudd_cost: 1.0}

  mdp:
    objective: charge       # expected charge left at the end; spudd_costs: the paper's costs
    # Table 4 midpoints of everything but the range sensors: controller/PC 16.1, motors 6.74,
    # blobfinder 12, gripper 10, bumpers 0.25.
    base_draw_w: 45.09
    # Until P2AT_POWER reports the battery's capacity (then that one is used): the power world's
    # scaled 2.7 Wh (sim_ode/worlds/power.yaml, derived in docs/SIMULATOR.md: the all-sensors
    # run crosses 15 % at about 157 s, before the second delivery, DESIGN.md section 12).
    capacity_wh: 2.7
    charge_step_pct: 0.5
    max_attempts: 3         # failed attempts at one target before the mission counts as stuck
    discount: 1.0
    failure_value: 0.0      # a failed mission leaves no charge worth counting
    failure_cost: 10.0      # objective spudd_costs only
