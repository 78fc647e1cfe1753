# A cubby (a shelf compartment) in front of the arm, its opening towards the base,
# on a stand, and the floor.
cuboid:
  bottom: {dims: [0.35, 0.5, 0.02], pose: [0.6, 0.0, 0.19, 1, 0, 0, 0]}
  top: {dims: [0.35, 0.5, 0.02], pose: [0.6, 0.0, 0.55, 1, 0, 0, 0]}
  left: {dims: [0.35, 0.02, 0.38], pose: [0.6, 0.26, 0.37, 1, 0, 0, 0]}
  right: {dims: [0.35, 0.02, 0.38], pose: [0.6, -0.26, 0.37, 1, 0, 0, 0]}
  back: {dims: [0.02, 0.54, 0.38], pose: [0.785, 0.0, 0.37, 1, 0, 0, 0]}
  stand: {dims: [0.3, 0.4, 0.18], pose: [0.6, 0.0, 0.09, 1, 0, 0, 0]}
halfspace:
  floor: {normal: [0, 0, 1], point: [0, 0, -0.07]}
