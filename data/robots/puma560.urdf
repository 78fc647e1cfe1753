<?xml version="1.0"?>
<!-- PUMA 560 from its standard DH table (src/robot/builtin.rs): joint i sits at
     the previous row's Tz(d)·Tx(a)·Rx(alpha), axis z. The <collision> primitives
     are a coarse hand-made envelope of the links (for `antik spheres` and for
     a world given without a sphere file); the flange's is a mesh
     (puma/meshes/link6_collision.stl, a closed cylinder, found as package `puma`
     beside this file), to which sphere models are fitted. The visual meshes are not
     shipped. -->
<robot name="puma560">
  <link name="link0"><collision><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><cylinder radius="0.15" length="0.05"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link0.stl"/></geometry></visual></link>
  <link name="link1"><collision><origin xyz="0 0 0.336" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.572"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link1.stl"/></geometry></visual></link>
  <link name="link2"><collision><origin xyz="0.2159 0 0.1" rpy="0 0 0"/><geometry><box size="0.58 0.14 0.16"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link2.stl"/></geometry></visual></link>
  <link name="link3"><collision><origin xyz="0.0203 0 0.15" rpy="0 0 0"/><geometry><sphere radius="0.08"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link3.stl"/></geometry></visual></link>
  <link name="link4"><collision><origin xyz="0 0 0.25" rpy="0 0 0"/><geometry><capsule radius="0.045" length="0.3"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link4.stl"/></geometry></visual></link>
  <link name="link5"><collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link5.stl"/></geometry></visual></link>
  <link name="link6"><collision><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><mesh filename="package://puma/meshes/link6_collision.stl"/></geometry></collision>
    <visual><geometry><mesh filename="package://puma/meshes/link6.stl"/></geometry></visual></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="link0"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.792526803190927" upper="2.792526803190927" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.672" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="link3"/><child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="1" velocity="1"/></joint>
  <joint name="j5" type="revolute"><parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="1" velocity="1"/></joint>
  <joint name="j6" type="revolute"><parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/><limit lower="-4.642575810304916" upper="4.642575810304916" effort="1" velocity="1"/></joint>
  <joint name="flange" type="fixed"><parent link="link6"/><child link="tool"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
</robot>
