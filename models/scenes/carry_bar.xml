<!-- Carry bar: the two-armed robot, a table, a 50 cm, 3 kg steel bar lying across the front of the table and a
     stand beside it. The bar is too long and heavy for one hand: held at one end it turns out of the grip; held
     near both ends by both hands (a closed chain) it is carried level.
     The declaration in <custom> is read without loading physics. -->
<mujoco model="carry_bar">
  <compiler angle="radian" meshdir="." />
  <option timestep="0.002" cone="elliptic" impratio="10" integrator="implicitfast"/>
  <include file="../robot/robot.xml"/>
  <custom>
    <text name="arms_bt:arms" data="left right"/>
    <text name="arms_bt:objects" data="table stand bar"/>
    <text name="arms_bt:movable" data="bar"/>
    <text name="arms_bt:role:table" data="surface"/>
    <text name="arms_bt:role:stand" data="surface"/>
    <numeric name="arms_bt:home" data="0 0.6 0 1.9 0 0.6 0"/>
    <!-- x, y [m], yaw [rad] -->
    <numeric name="arms_bt:seed_range:bar" data="0.40 0.44 -0.02 0.02 -0.1 0.1"/>
  </custom>
  <worldbody>
    <light pos="0.4 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.9 0.9 0.9 1"/>
    <body name="table" pos="0.55 0 0.35">
      <geom name="table" type="box" size="0.4 0.7 0.35" rgba="0.6 0.45 0.3 1" friction="0.8 0.02 0.002"/>
      <site name="table_surface" pos="0 0 0.35" size="0.01"/>
    </body>
    <body name="stand" pos="0.66 0 0.75">
      <geom name="stand" type="box" size="0.06 0.3 0.05" rgba="0.45 0.45 0.5 1" friction="0.8 0.02 0.002"/>
      <site name="stand_surface" pos="0 0 0.05" size="0.01"/>
    </body>
    <body name="bar" pos="0.42 0 0.72">
      <freejoint name="bar"/>
      <geom name="bar" type="box" size="0.02 0.25 0.02" mass="3" rgba="0.55 0.55 0.6 1"
            condim="4" friction="1.0 0.02 0.002"/>
    </body>
  </worldbody>
</mujoco>
