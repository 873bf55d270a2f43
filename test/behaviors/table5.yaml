# The paper's Table 5 objectives plans (DESIGN.md section 11), planned against behaviors/lib.yaml
# by test_behaviors_plan.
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
      - {goal: GOTO_XYT, seq: 1, rank: 1, params: {x: 5.5, y: -5.5, theta: 0.0}}
  - name: Drop
    state: [carrying]       # Drop follows the grab and the delivery
    tasks:
      - {goal: RELEASE_OBJECT, seq: 1, rank: 1}
  - name: Hallway
    tasks:
      - {goal: AVOID_OBSTACLE_TARGET, seq: 1, rank: 2, maintain: true}
      - {goal: XY_LOCATION, seq: 1, rank: 1, params: {x: 5.0, y: 4.0}}
