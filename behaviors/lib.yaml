# The P2AT's behavior library: one entry per behavior, the paper's tuple {I, P, D, G, C, v}
# (section 3.1) plus the implementation that realises it. Format: docs/LIBRARY.md (DESIGN.md
# section 11). Conditions are kebab-case and each has a predicate in behaviors/predicates.cc;
# docs/BEHAVIORS.md gives every behavior's rule and every predicate's test. Where an entry
# differs from the paper's Tables 1-3, docs/BEHAVIORS.md ("Differences from the paper") says
# why. The VFH behavior of the hallway experiment is the add-on behaviors/vfh.yaml.
behaviors:
  # --- Going places (odometry) ---------------------------------------------------------------
  - name: GoToXY                        # paper Table 2
    implementation: go_to_xy
    params: {max_speed_m_s: 0.5, max_rot_rad_s: 1.0}
    initial: {active: [], passive: []}
    post:
      add: [desired-x-location, desired-y-location, all-stop]
      delete: []
    data: [position, odometry, pose-estimate]
    goals: [XY_LOCATION]
    controls: [velocity, rotation_velocity]
    vote: {min: 3, max: 3}              # 3 constant

  - name: GoToXYT                       # paper section 4.2; serves Deliver's GOTO_XYT
    implementation: go_to_xyt
    params: {max_speed_m_s: 0.5, max_rot_rad_s: 1.0}
    initial: {active: [], passive: []}
    post:
      add: [desired-x-location, desired-y-location, desired-theta, all-stop]
      delete: []
    data: [position, odometry, pose-estimate]
    goals: [GOTO_XYT]
    controls: [velocity, rotation_velocity]
    vote: {min: 3, max: 3}

  - name: TurnToHeading
    implementation: turn_to_heading
    params: {max_rot_rad_s: 0.8}
    initial: {active: [], passive: []}
    post:
      add: [desired-theta]
      delete: []
    data: [odometry, pose-estimate]
    goals: [TURN_TO_HEADING]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 3}

  # --- Obstacle avoidance before contact (range sensing) -------------------------------------
  - name: SonarAroundObstacle           # the paper's AroundObstacle, Table 2
    implementation: around_obstacle
    params: {sensor: sonar, threshold_m: 0.6, vote_close: 4}
    initial:
      active: []                        # paper: not-carrying; not restored (docs/LIBRARY.md)
      passive: [threshold-min]
    post:
      add: [avoid-obstacle-target]
      delete: []
    data: [sonar]
    goals: [AVOID_OBSTACLE_TARGET]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 4}              # 0 if nothing is close, 4 if an obstacle is close

  - name: LaserAroundObstacle           # paper Table 1
    implementation: around_obstacle
    params: {sensor: laser, threshold_m: 0.6, vote_close: 7}
    initial:
      active: []                        # paper: not-carrying; not restored (docs/LIBRARY.md)
      passive: [threshold-min]
    post:
      add: [avoid-obstacle-target]
      delete: []
    data: [laser]
    goals: [AVOID_OBSTACLE_TARGET]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 7}              # 0 if nothing is close, 7 if an obstacle is close

  - name: BackAway
    implementation: back_away
    params: {too_close_m: 0.25, clearance_m: 0.5}
    initial: {active: [], passive: [front-blocked]}
    post:
      add: [front-clear]
      delete: []
    data: [sonar]
    goals: [CLEAR_FRONT]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 5}

  # --- Recovery after contact or a stall ------------------------------------------------------
  - name: BumperBackOff
    implementation: bumper_back_off
    params: {back_m: 0.25, turn_rad: 0.6}
    initial: {active: [], passive: [bumped]}
    post:
      add: [bump-clear]
      delete: []
    data: [bumpers, odometry]
    goals: [RECOVER_BUMP]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 9}

  - name: StallRecovery
    implementation: stall_recovery
    params: {escape_m: 0.3, turn_rad: 0.8}
    initial: {active: [], passive: [stalled]}
    post:
      add: [not-stalled]
      delete: []
    data: [odometry, sonar]
    goals: [RECOVER_STALL]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 8}

  # --- Exploring (needs range sensing all round to be safe) -----------------------------------
  - name: SonarCoverageExplore          # sonar; serves the paper's WallFollow (Table 6a)
    # The coverage explorer (docs/BEHAVIORS.md): it follows the least-visited open direction
    # over a visited grid kept on odometry. docs/LIBRARY.md maps the paper's names to entries.
    implementation: coverage_explore
    params: {sensor: sonar, look_m: 4.0, open_m: 0.7, max_speed_m_s: 0.6, vote: 2}
    initial: {active: [not-carrying], passive: []}   # searches only empty-handed (docs/LIBRARY.md)
    post:
      add: [moving]
      delete: []
    data: [sonar, odometry, pose-estimate, map]
    goals: [EXPLORE]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 2}

  - name: LaserCoverageExplore          # laser for free space ahead, sonar behind and for turns
    implementation: coverage_explore
    # Votes 3, above the sonar explorer's 2: with both in Find/Get the better-sighted one drives
    # (at equal votes the tie went to the earlier child, the sonar one, and the laser never drove).
    params: {sensor: laser, look_m: 4.0, open_m: 0.7, max_speed_m_s: 0.6, vote: 3}
    initial: {active: [not-carrying], passive: []}   # searches only empty-handed (docs/LIBRARY.md)
    post:
      add: [moving]
      delete: []
    data: [laser, sonar, odometry, pose-estimate, map]
    goals: [EXPLORE]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 3}

  - name: SonarWallFollow               # wall following on sonar (paper 4.2), for OPs that want it
    implementation: wall_follow
    params: {sensor: sonar, side: left, follow_m: 0.5}
    initial: {active: [], passive: []}
    post:
      add: [moving]
      delete: []
    data: [sonar]
    goals: [FOLLOW_WALL]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 2}

  - name: Wander
    implementation: wander
    params: {seed: 1}
    initial: {active: [], passive: []}
    post:
      add: [moving]
      delete: []
    data: [sonar]
    goals: [WANDER]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 1}

  # --- Finding and approaching a coloured target (blobfinder) ---------------------------------
  - name: LocateTarget                  # camera search, then keeps the camera on the target
    implementation: locate_target
    params: {color: yellow}
    initial: {active: [], passive: []}
    post:
      add: [target-visible]
      delete: []
    data: [blobfinder]
    goals: [VISUAL_TRACK_OBJECT]
    controls: [camera]
    vote: {min: 0, max: 1}

  - name: SonarApproachTarget
    implementation: approach_target
    params: {sensor: sonar, color: yellow}
    initial: {active: [not-carrying], passive: [target-visible]}   # approaches only empty-handed
    post:
      add: [target-visible, target-in-gripper]
      delete: []
    data: [blobfinder, sonar, gripper]
    goals: [VISUAL_TRACK_OBJECT]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 5}

  - name: LaserApproachTarget
    implementation: approach_target
    params: {sensor: laser, color: yellow}
    initial: {active: [not-carrying], passive: [target-visible]}   # approaches only empty-handed
    post:
      add: [target-visible, target-in-gripper]
      delete: []
    data: [blobfinder, laser, gripper]
    goals: [VISUAL_TRACK_OBJECT]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 6}

  - name: VisualTrackObject             # turns the robot to keep the target centred
    implementation: visual_track_object
    params: {color: yellow}
    initial: {active: [], passive: [target-visible]}
    post:
      add: [target-centered]
      delete: []
    data: [blobfinder]
    goals: [FACE_OBJECT]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 3}

  - name: ScanForTarget                 # turns in place to look for the target
    implementation: scan_for_target
    params: {color: yellow}
    initial: {active: [], passive: []}
    post:
      add: [target-visible]
      delete: []
    data: [blobfinder, sonar]
    goals: [FIND_OBJECT]
    controls: [velocity, rotation_velocity]
    vote: {min: 0, max: 2}

  - name: CameraHome
    implementation: camera_home
    initial: {active: [], passive: []}
    post:
      add: [camera-centered]
      delete: []
    data: [blobfinder]
    goals: [CENTER_CAMERA]
    controls: [camera]
    vote: {min: 0, max: 1}

  # --- Gripper ---------------------------------------------------------------------------------
  - name: Grab
    implementation: grab
    initial: {active: [], passive: [target-in-gripper]}
    post:
      add: [carrying, lift-up]
      delete: [not-carrying, gripper-open, lift-down]
    data: [gripper]
    goals: [GRAB_OBJECT]
    controls: [gripper]
    vote: {min: 0, max: 5}

  - name: Release
    implementation: release
    # Releases only what it carries: in one OP it is linked to Grab's `carrying` (docs/LIBRARY.md);
    # it acts until its adds hold (see docs/BEHAVIORS.md).
    initial: {active: [carrying], passive: []}
    post:
      add: [not-carrying, gripper-open, lift-down]
      delete: [carrying, lift-up]
    data: [gripper]
    goals: [RELEASE_OBJECT]
    controls: [gripper]
    vote: {min: 0, max: 5}

  - name: LiftUp
    implementation: gripper_lift
    params: {direction: up}
    initial: {active: [], passive: []}
    post:
      add: [lift-up]
      delete: [lift-down]
    data: [gripper]
    goals: [LIFT_GRIPPER]
    controls: [gripper]
    vote: {min: 0, max: 2}

  - name: LiftDown
    implementation: gripper_lift
    params: {direction: down}
    initial: {active: [], passive: []}
    post:
      add: [lift-down]
      delete: [lift-up]
    data: [gripper]
    goals: [LOWER_GRIPPER]
    controls: [gripper]
    vote: {min: 0, max: 2}

  - name: OpenGripper
    implementation: gripper_paddles
    params: {command: open}
    initial: {active: [], passive: []}
    post:
      add: [gripper-open]
      delete: [gripper-closed]
    data: [gripper]
    goals: [OPEN_GRIPPER]
    controls: [gripper]
    vote: {min: 0, max: 2}

  - name: CloseGripper
    implementation: gripper_paddles
    params: {command: close}
    initial: {active: [], passive: []}
    post:
      add: [gripper-closed]
      delete: [gripper-open]
    data: [gripper]
    goals: [CLOSE_GRIPPER]
    controls: [gripper]
    vote: {min: 0, max: 2}

  # --- Default ---------------------------------------------------------------------------------
  - name: AllStop                       # the default hierarchy and the failed-OP fallback
    implementation: all_stop
    initial: {active: [], passive: []}
    post:
      add: [all-stop]
      delete: []
    data: []
    goals: [ALL_STOP]
    controls: [velocity, rotation_velocity]
    vote: {min: 1, max: 1}
