# The collection of one target as ONE objectives plan (issue 13, line 4): Table 5's three OPs
# (Find/Get, Deliver, Drop) as the sequence steps 1, 2 and 3 of a single OP, so the sequencer
# builds one hierarchy for the whole cycle. Nothing in it orders the parts but the sequence
# numbers and the library's descriptions: the planner links Grab's `carrying` to Release's active
# condition, orders Grab after the explorers and approachers (it deletes the `not-carrying` they
# need: a threat) and gates each step on the completion of the steps before it. The hierarchy,
# drawn by `dbhg_plan --dot`, and the runs are in docs/RESULTS.md. Run by
# `tools/experiment power --plan tools/plans/collect_one.yaml` (sent once per target by
# dbhg_deliberator, as collect.yaml's three OPs are).
ops:
  - name: Collect
    state: [not-carrying]   # each collection starts empty-handed
    tasks:
      # Step 1, Find/Get. Table 5 puts GRAB_OBJECT at sequence 2 of Find/Get; here the planner
      # derives that order from the threat (Grab after the approachers), so it shares step 1.
      - {goal: EXPLORE, seq: 1, rank: 1, maintain: true}
      - {goal: VISUAL_TRACK_OBJECT, seq: 1, rank: 1, params: {color: yellow}}
      - {goal: GRAB_OBJECT, seq: 1, rank: 1}
      # Step 2, Deliver.
      - {goal: AVOID_OBSTACLE_TARGET, seq: 2, rank: 2, maintain: true}
      - {goal: GOTO_XYT, seq: 2, rank: 1, params: {x: 5.5, y: -5.5, theta: 0.0}}
      # Step 3, Drop.
      - {goal: RELEASE_OBJECT, seq: 3, rank: 1}

deliberator:
  # collect.yaml's three timeouts added up (Find/Get 200 + Deliver 120 + Drop 30 s of sim time).
  op_timeout_s: {Collect: 350}
  # As collect.yaml; failure_s is the one OP's timeout. The strategies and the MDP's draws are
  # the defaults, which are collect.yaml's (docs/DELIBERATOR.md).
  targets:
    - name: first
      success: {sonar: 1.0, laser: 1.0}
      duration_s: 75
      failure_s: 350
    - name: second
      success: {sonar: 0.3, laser: 0.9}
      duration_s: 75
      failure_s: 350
  mdp:
    capacity_wh: 2.7        # until P2AT_POWER reports the capacity, as collect.yaml
