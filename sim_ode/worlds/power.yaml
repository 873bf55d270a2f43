# Fig. 4 of the paper: find two yellow targets and deliver them to the area at (5.5, -5.5),
# under the power strategies none / strict / lenient / predictive.
#
# A 14 m x 14 m arena. The east and south (start, first target, delivery area) are open, with a
# few large boxes whose faces a sonar ring sees well. The north-west room holds the second
# target in a chamber at the end of a narrow (1.4 m), straight passage that runs along the
# bearing from the target back to the delivery area (so that Deliver can drive straight out).
# The passage is lined by
#  - a louvre of boards at 60 deg to it (north-east side): a sonar pulse across the passage meets
#    them 60 deg from normal, beyond the 40 deg specular limit, so they are nearly invisible;
#  - a fence of thin posts (6 cm, 0.4 m apart) that fall between the sonar cones' rays.
# A baffle outside the doorway hides the passage from the open part (the camera saw the target
# from the start). The laser (1 deg beams) sees all of it. Sonar-only navigation there usually
# gets stuck or collides; laser navigation passes (docs/SIMULATOR.md gives the measured rates
# and why the layout is what it is).
#
# Battery scale (DESIGN.md section 12; derivation in docs/SIMULATOR.md): the capacity that puts
# the all-sensors run's 15 % crossing at 0.9 T, T its measured mission time: P * 0.9 T / 3600 / 0.85.
# Measured on the whole stack (tools/experiment power, strategy none, seeds 1 to 10, at the earlier
# 5.0 Wh, with the frontier explorer and laser odometry): T = 174 s (median), mean draw P = 52.6 W,
# so 52.6 * 0.9 * 174 / 3600 / 0.85 = 2.7 Wh. The real pack is 259.2 Wh
# (p2at_sim --battery-capacity-wh 259.2).
name: power
description: collection task, open first target, second target down a narrow cluttered passage, delivery at (5.5, -5.5)
start: {x_m: 0.0, y_m: -2.0, theta_deg: 90.0}
walls:
  # Arena.
  - {from: [-7.0, -7.0], to: [7.0, -7.0]}
  - {from: [7.0, -7.0], to: [7.0, 7.0]}
  - {from: [7.0, 7.0], to: [-7.0, 7.0]}
  - {from: [-7.0, 7.0], to: [-7.0, -7.0]}
  # The north-west room (x in [-7, -1], y in [1, 7]). Its doorway, x in [-3.285, -1.115] on the south
  # wall, opens into the passage: 1.4 m wide, 3 m long, running at 139.8 deg from (-2.2, 1.0) (the
  # bearing from the target back to the delivery area), into a 2.2 m x 1.8 m chamber that holds the
  # second target (room to turn round with it).
  - {from: [-7.0, 1.0], to: [-3.285, 1.0]}
  - {from: [-1.115, 1.0], to: [-1.0, 1.0]}
  - {from: [-1.0, 1.0], to: [-1.0, 7.0]}
  # A baffle 2 m outside the doorway, square to the passage: it hides the passage and the chamber
  # from the open part; the way in and out goes round either end of it.
  - {from: [-0.091, 0.398], to: [-1.252, -0.978]}
  # The chamber: shoulders, sides and far end.
  - {from: [-4.041, 3.47], to: [-3.783, 3.776]}
  - {from: [-4.944, 2.4], to: [-5.202, 2.095]}
  - {from: [-3.783, 3.776], to: [-5.158, 4.937]}
  - {from: [-5.202, 2.095], to: [-6.577, 3.256]}
  - {from: [-5.158, 4.937], to: [-6.577, 3.256]}
boxes:
  # Open part: large boxes with faces square to the open lanes.
  - {center: [2.0, 1.0], size: [1.0, 1.0], height_m: 0.8}
  - {center: [4.5, -2.0], size: [1.2, 0.8], height_m: 0.8}
  - {center: [-3.5, -3.5], size: [1.0, 1.5], height_m: 0.8}
  - {center: [1.5, -5.0], size: [0.8, 0.8], height_m: 0.8}
  # Louvre along the passage's north-east side: 0.7 m boards at 60 deg to the passage, 0.3 m apart,
  # inner ends on the side line: a sonar pulse across the passage meets them 60 deg from normal,
  # beyond the 40 deg specular limit.
  - {center: [-1.168, 1.441], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-1.397, 1.635], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-1.626, 1.828], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-1.855, 2.022], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-2.085, 2.215], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-2.314, 2.409], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-2.543, 2.602], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-2.772, 2.796], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-3.002, 2.989], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-3.231, 3.183], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-3.46, 3.376], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
  - {center: [-3.689, 3.57], size: [0.7, 0.04], yaw_deg: 80, height_m: 0.8}
cylinders:
  # Fence of thin posts (6 cm, 0.4 m apart) along the passage's south-west side: they fall
  # between the rays of the sonar cones.
  - {center: [-3.476, 1.161], radius_m: 0.03}
  - {center: [-3.782, 1.419], radius_m: 0.03}
  - {center: [-4.088, 1.677], radius_m: 0.03}
  - {center: [-4.393, 1.935], radius_m: 0.03}
  - {center: [-4.699, 2.193], radius_m: 0.03}
targets:
  - {name: first, position: [3.5, 3.0], color: yellow}
  - {name: second, position: [-5.333, 3.645], color: yellow}
delivery: {center: [5.5, -5.5], size: [1.5, 1.5]}
battery: {capacity_wh: 2.7, initial_pct: 100}
stuck: {window_s: 10, distance_m: 0.3}
