# antik spheres --robot ur5 --radius 0.055 --samples 2000: spheres along the segments between
# consecutive link origins, on the link each segment is rigid in; self-collision pairs
# ignored: adjacent links, and pairs colliding in all or none of 2000 random configurations.
collision_spheres:
  base:
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0, 0, 0.04458]
      radius: 0.055
    - center: [0, 0, 0.089159]
      radius: 0.055
  link2:
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0.053125, 0, 0]
      radius: 0.055
    - center: [0.10625, 0, 0]
      radius: 0.055
    - center: [0.159375, 0, 0]
      radius: 0.055
    - center: [0.2125, 0, 0]
      radius: 0.055
    - center: [0.265625, 0, 0]
      radius: 0.055
    - center: [0.31875, 0, 0]
      radius: 0.055
    - center: [0.371875, 0, 0]
      radius: 0.055
    - center: [0.425, 0, 0]
      radius: 0.055
  link3:
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0.049031, 0, 0]
      radius: 0.055
    - center: [0.098063, 0, 0]
      radius: 0.055
    - center: [0.147094, 0, 0]
      radius: 0.055
    - center: [0.196125, 0, 0]
      radius: 0.055
    - center: [0.245156, 0, 0]
      radius: 0.055
    - center: [0.294188, 0, 0]
      radius: 0.055
    - center: [0.343219, 0, 0]
      radius: 0.055
    - center: [0.39225, 0, 0]
      radius: 0.055
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0, 0, 0.054575]
      radius: 0.055
    - center: [0, 0, 0.10915]
      radius: 0.055
  link4:
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0, 0, 0.047325]
      radius: 0.055
    - center: [0, 0, 0.09465]
      radius: 0.055
  link5:
    - center: [0, 0, 0]
      radius: 0.055
    - center: [0, 0, 0.04115]
      radius: 0.055
    - center: [0, 0, 0.0823]
      radius: 0.055
  link6:
    - center: [0, 0, 0]
      radius: 0.055
self_collision_ignore:
  base: [link1, link2]
  link1: [link2]
  link2: [link3]
  link3: [link4, link5]
  link4: [link5, link6]
  link5: [link6, tool]
  link6: [tool]
