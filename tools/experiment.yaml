# The configuration of the paper's experiments: every parameter `tools/experiment hallway` and
# `tools/experiment power` use, in one place (issue 13, line 3). tools/experiment takes its values
# from here, checks them against the files they name, and writes the outcome of that check into
# every summary.json (`config`). `tools/experiment freeze` records the commit and the SHA-256 of
# every file named below; from then on a run on other inputs or other code says so
# (`config.matches: false`), and the confirmation seeds run only on the frozen configuration.
# docs/RESULTS.md lists every change made to this configuration since the first committed results.

frozen:
  commit: null
  date: null
  sha256: {}

seeds:
  exploration: {first: 1, count: 30}       # looked at, and any tuning is done on these
  confirmation: {first: 101, count: 30}    # run once on the frozen configuration, never tuned on

bootstrap: {resamples: 10000, level: 0.95, seed: 13}

power:                                      # Fig. 4, the collection task
  world: sim_ode/worlds/power.yaml
  scaled_capacity_wh: 2.7                   # must equal the world's battery.capacity_wh
  real_capacity_wh: 259.2                   # three 12 V 7.2 Ah batteries (p2at_reference.yaml)
  initial_charge_pct: 100                   # must equal the world's battery.initial_pct
  libraries: [behaviors/lib.yaml]
  plan: tools/plans/collect.yaml            # the deliberator's settings: its `deliberator:` section
  op_timeout_s: {Find/Get: 200, Deliver: 120, Drop: 30}   # must equal the plan's
  until_delivered: 2                        # a trial ends when both targets are delivered...
  max_sim_s: 400                            # ...or after this much sim time
  trial_timeout_wall_s: 300                 # wall-clock limit per trial (a hang, not a result)
  strategies: [none, strict, lenient, predictive]

hallway:                                    # Fig. 3, the hallway traverse
  world: sim_ode/worlds/hallway.yaml
  plan: tools/plans/hallway.yaml
  variants:
    baseline: [behaviors/lib.yaml]
    vfh: [behaviors/lib.yaml, behaviors/vfh.yaml]
  op_timeout_s: {Traverse: 90}              # must equal the plan's
  max_sim_s: 90
  trial_timeout_wall_s: 300
