# A table in front of the arm with six boxes on it, and the floor (cuRobo's world
# schema; poses [x, y, z, qw, qx, qy, qz] in the robot's base frame, metres).
cuboid:
  table: {dims: [0.7, 1.2, 0.05], pose: [0.65, 0.0, -0.025, 1, 0, 0, 0]}
  box1: {dims: [0.15, 0.15, 0.2], pose: [0.45, 0.35, 0.1, 1, 0, 0, 0]}
  box2: {dims: [0.2, 0.1, 0.15], pose: [0.55, -0.3, 0.075, 0.9659258, 0, 0, 0.258819]}
  box3: {dims: [0.1, 0.1, 0.3], pose: [0.75, 0.1, 0.15, 1, 0, 0, 0]}
  box4: {dims: [0.2, 0.2, 0.1], pose: [0.8, -0.35, 0.05, 1, 0, 0, 0]}
  box5: {dims: [0.12, 0.25, 0.12], pose: [0.85, 0.4, 0.06, 0.9238795, 0, 0, 0.3826834]}
  box6: {dims: [0.1, 0.1, 0.1], pose: [0.4, -0.05, 0.05, 1, 0, 0, 0]}
halfspace:
  floor: {normal: [0, 0, 1], point: [0, 0, -0.07]}
