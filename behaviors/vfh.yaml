# Add-on library for the hallway experiment (paper section 4.1, Table 3): give it as a second
# --behaviors after lib.yaml. Adding VFH takes this entry and behaviors/vfh.{h,cc}; the
# sequencer is not changed (docs/ADDING_A_BEHAVIOR.md). Parameters and their sources:
# behaviors/vfh.h and docs/BEHAVIORS.md.
#
# Goals: Table 3's XY_LOCATION and AVOID_OBSTACLES.TARGET (AVOID_OBSTACLE_TARGET), and, our
# extension, GOTO_XYT: given the task's `theta`, VFH ends with a turn to that heading as GoToXYT
# does, so it adds desired-theta too. In Deliver it then serves GOTO_XYT (which gives it x, y,
# theta) and the avoidance task, and it reaches the goal itself. docs/BEHAVIORS.md, difference 7.
behaviors:
  - name: VFH
    implementation: vfh
    params: {max_speed_m_s: 0.5, threshold: 400, s_max: 18, safety_m: 0.1}
    initial: {active: [], passive: []}
    post:
      add: [desired-x-location, desired-y-location, all-stop, desired-theta]
      delete: []
    data: [position, laser, odometry, pose-estimate]
    goals: [XY_LOCATION, GOTO_XYT, AVOID_OBSTACLE_TARGET]
    controls: [velocity, rotation_velocity]
    vote: {min: 6, max: 6}                        # 6 constant (Table 3)
