# antik spheres --robot panda --radius 0.06 --samples 2000: spheres along the segments between
# consecutive link origins, on the link each segment is rigid in; self-collision pairs
# ignored: adjacent links, and pairs colliding in all or none of 2000 random configurations.
collision_spheres:
  base:
    - center: [0, 0, 0]
      radius: 0.06
    - center: [0, 0, 0.0555]
      radius: 0.06
    - center: [0, 0, 0.111]
      radius: 0.06
    - center: [0, 0, 0.1665]
      radius: 0.06
    - center: [0, 0, 0.222]
      radius: 0.06
    - center: [0, 0, 0.2775]
      radius: 0.06
    - center: [0, 0, 0.333]
      radius: 0.06
  link1:
    - center: [0, 0, 0]
      radius: 0.06
  link2:
    - center: [0, -0, 0]
      radius: 0.06
    - center: [0, -0.052667, 0]
      radius: 0.06
    - center: [0, -0.105333, 0]
      radius: 0.06
    - center: [0, -0.158, 0]
      radius: 0.06
    - center: [0, -0.210667, 0]
      radius: 0.06
    - center: [0, -0.263333, 0]
      radius: 0.06
    - center: [0, -0.316, 0]
      radius: 0.06
  link3:
    - center: [0, 0, 0]
      radius: 0.06
    - center: [0.04125, 0, 0]
      radius: 0.06
    - center: [0.0825, 0, 0]
      radius: 0.06
  link4:
    - center: [-0, 0, 0]
      radius: 0.06
    - center: [-0.011786, 0.054857, 0]
      radius: 0.06
    - center: [-0.023571, 0.109714, 0]
      radius: 0.06
    - center: [-0.035357, 0.164571, 0]
      radius: 0.06
    - center: [-0.047143, 0.219429, 0]
      radius: 0.06
    - center: [-0.058929, 0.274286, 0]
      radius: 0.06
    - center: [-0.070714, 0.329143, 0]
      radius: 0.06
    - center: [-0.0825, 0.384, 0]
      radius: 0.06
  link5:
    - center: [0, 0, 0]
      radius: 0.06
  link6:
    - center: [0, 0, 0]
      radius: 0.06
    - center: [0.044, 0, 0]
      radius: 0.06
    - center: [0.088, 0, 0]
      radius: 0.06
  link7:
    - center: [0, 0, 0]
      radius: 0.06
    - center: [0, 0, 0.0535]
      radius: 0.06
    - center: [0, 0, 0.107]
      radius: 0.06
self_collision_ignore:
  base: [link1, link2, link3]
  link1: [link2, link3, link4, link5, link6]
  link2: [link3, link4, link5, link6]
  link3: [link4, link5, link6, link7]
  link4: [link5, link6, link7]
  link5: [link6, link7]
  link6: [link7, tool]
  link7: [tool]
