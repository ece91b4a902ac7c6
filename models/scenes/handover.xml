<!-- Handover: the two-armed robot, a wide table, a 5 cm block on a narrow post at the far left (+y)
     end that only the left arm reaches, and a walled tray at the far right (-y) end that only the right
     arm reaches. Moving the block into the tray takes both hands: the left hand gives it to the right.
     The post is narrower than the block, so that a hand can take it from the side as well as from above
     (a side grasp's palm reaches below the block's bottom face): the receiving hand then takes it from
     above, as the tray needs.
     The declaration in <custom> is read without loading physics. -->
<mujoco model="handover">
  <compiler angle="radian" meshdir="." />
  <option timestep="0.002" cone="elliptic" impratio="10" integrator="implicitfast"/>
  <include file="../robot/robot.xml"/>
  <custom>
    <text name="arms_bt:arms" data="left right"/>
    <text name="arms_bt:objects" data="table tray post block"/>
    <text name="arms_bt:movable" data="block"/>
    <text name="arms_bt:role:table" data="surface"/>
    <text name="arms_bt:role:tray" data="surface"/>
    <!-- joint values [rad] both arms start from -->
    <numeric name="arms_bt:home" data="0 0.6 0 1.9 0 0.6 0"/>
    <!-- x, y [m], yaw [rad]: on the post's 6 cm top; at y > 0.55 only the left arm reaches the block -->
    <numeric name="arms_bt:seed_range:block" data="0.41 0.43 0.67 0.69 -0.5 0.5"/>
  </custom>
  <worldbody>
    <light pos="0.4 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.9 0.9 0.9 1"/>
    <body name="table" pos="0.55 0 0.35">
      <geom name="table" type="box" size="0.4 0.85 0.35" rgba="0.6 0.45 0.3 1" friction="0.8 0.02 0.002"/>
      <site name="table_surface" pos="0 0 0.35" size="0.01"/>
    </body>
    <body name="tray" pos="0.42 -0.68 0.705">
      <geom name="tray_floor" type="box" size="0.11 0.11 0.005" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_px" type="box" size="0.005 0.11 0.02" pos="0.105 0 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_nx" type="box" size="0.005 0.11 0.02" pos="-0.105 0 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_py" type="box" size="0.11 0.005 0.02" pos="0 0.105 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_ny" type="box" size="0.11 0.005 0.02" pos="0 -0.105 0.025" rgba="0.3 0.5 0.3 1"/>
      <site name="tray_surface" pos="0 0 0.005" size="0.01"/>
    </body>
    <body name="post" pos="0.42 0.68 0.75">
      <geom name="post" type="box" size="0.03 0.03 0.05" rgba="0.45 0.45 0.5 1" friction="0.8 0.02 0.002"/>
    </body>
    <body name="block" pos="0.42 0.68 0.826">
      <freejoint name="block"/>
      <geom name="block" type="box" size="0.025 0.025 0.025" mass="0.2" rgba="0.8 0.2 0.2 1"
            condim="4" friction="1.2 0.02 0.002"/>
    </body>
  </worldbody>
</mujoco>
