# A shelf of two compartments on a cabinet, its opening towards -x, and the floor
# (cuRobo's world schema; poses [x, y, z, qw, qx, qy, qz] in the world frame,
# metres): the scene of `antik place` in the README, with the grasp poses of
# data/poses/shelf_grasps.csv inside the compartments.
cuboid:
  cabinet: {dims: [0.4, 1.0, 0.38], pose: [1.1, 0.0, 0.19, 1, 0, 0, 0]}
  board_low: {dims: [0.4, 1.0, 0.02], pose: [1.1, 0.0, 0.39, 1, 0, 0, 0]}
  board_mid: {dims: [0.4, 1.0, 0.02], pose: [1.1, 0.0, 0.74, 1, 0, 0, 0]}
  top: {dims: [0.4, 1.0, 0.02], pose: [1.1, 0.0, 1.09, 1, 0, 0, 0]}
  back: {dims: [0.02, 1.04, 1.1], pose: [1.31, 0.0, 0.55, 1, 0, 0, 0]}
  left: {dims: [0.4, 0.02, 1.1], pose: [1.1, 0.51, 0.55, 1, 0, 0, 0]}
  right: {dims: [0.4, 0.02, 1.1], pose: [1.1, -0.51, 0.55, 1, 0, 0, 0]}
halfspace:
  floor: {normal: [0, 0, 1], point: [0, 0, 0]}
