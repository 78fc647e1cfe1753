# A wall in front of the arm with a narrow horizontal slot (20 cm high, 50 cm wide)
# to reach through, and a table behind it; the floor (cuRobo's world schema, base
# frame, metres).
cuboid:
  below: {dims: [0.04, 1.2, 0.38], pose: [0.42, 0.0, 0.19, 1, 0, 0, 0]}
  above: {dims: [0.04, 1.2, 0.41], pose: [0.42, 0.0, 0.785, 1, 0, 0, 0]}
  left: {dims: [0.04, 0.35, 0.2], pose: [0.42, 0.425, 0.48, 1, 0, 0, 0]}
  right: {dims: [0.04, 0.35, 0.2], pose: [0.42, -0.425, 0.48, 1, 0, 0, 0]}
  table: {dims: [0.4, 1.0, 0.04], pose: [0.7, 0.0, 0.3, 1, 0, 0, 0]}
halfspace:
  floor: {normal: [0, 0, 1], point: [0, 0, -0.07]}
