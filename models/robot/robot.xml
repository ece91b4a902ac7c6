<!-- The two-armed robot: a torso carrying two 7-DOF WAM-like arms, attached
     from wam_arm.xml with the prefixes "left/" and "right/". -->
<!-- The asset path is written from models/*/ so that this file loads both on
     its own and when a scene in models/scenes/ includes it. -->
<mujoco model="two_arm_robot">
  <compiler angle="radian"/>
  <asset>
    <model name="wam_arm" file="../robot/wam_arm.xml"/>
  </asset>
  <worldbody>
    <body name="torso" pos="0 0 0">
      <geom name="torso" type="box" size="0.11 0.12 0.45" pos="-0.12 0 0.55" rgba="0.35 0.4 0.5 1"/>
      <geom name="head" type="sphere" size="0.1" pos="-0.12 0 1.12" rgba="0.35 0.4 0.5 1"/>
      <frame name="left_mount" pos="0 0.24 1.0">
        <attach model="wam_arm" body="base" prefix="left/"/>
      </frame>
      <frame name="right_mount" pos="0 -0.24 1.0">
        <attach model="wam_arm" body="base" prefix="right/"/>
      </frame>
    </body>
  </worldbody>
</mujoco>
