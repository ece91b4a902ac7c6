<!-- impact_nut: the ARM-S tool-use scene. The two-armed robot, a table, a tray, an impact driver
     `impact` lying on the table, a fixture holding a horizontal bolt with a nut threaded on it, and a
     catch (a chute) under the bolt's tip that brings the freed nut to rest on the table.

     All of it is physics; the tool's mechanism (arms_bt/physics/mechanisms.py) only sets the socket
     motor from the trigger's position and switches the equalities impact/drive, nut/hold and nut/lock.

     Physical parameters (SI units; margins are ratios of capacity to demand):
       driver mass            0.80 kg (barrel 0.35, nose 0.05, handle 0.10, battery 0.25, trigger 0.01, socket 0.04)
       trigger                slide 0..8 mm into the handle's back, spring 250 N/m with springref -8 mm:
                              preload 2.0 N, 4.0 N at full travel; the motor runs past 6 mm (3.5 N), stops below 5 mm
       trigger finger (hand)  slide 0..45 mm, servo kp 1000 N/m, 8 N force limit: 2x the spring at full travel
       socket                 velocity servo, 18 rad/s (2.9 rev/s), torque limit 0.30 Nm
       socket float           slide 0..30 mm into the nose, damper 100 N s/m, return spring 20 N/m, preload 0.04 N:
                              pressed on the nut it takes the nut's 18 mm rise (the hand may hold still) and
                              hardly pushes the freed nut back
       nut                    M16-like hex ring, 24 mm across flats, 13 mm thick, 0.03 kg;
                              turn frictionloss 0.08 Nm: the socket's 0.30 Nm is 3.75x; no torque, no turn
       thread                 pitch 2 mm (rise = turn * 0.002 / 2pi), 18 mm of thread ahead of the nut:
                              the nut is off the bolt after 9 turns (about 4 s of trigger: the socket turns at
                              about 14.4 rad/s against the nut's friction)
       grip                   servo kp 4000 N/m, 60 N limit (wam_arm.xml): about 30 N a pad on the handle
                              (measured); friction 1.5 gives 89 N against the driver's 7.8 N weight plus the
                              finger's 8 N (5.6x) and about 1.4 Nm about the approach axis against the socket's
                              0.30 Nm reaction (4.7x)

     Bolt axis: world -x (pointing at the robot), tip at (0.76, -0.12, 0.90): the right hand reaches the socket
     onto the nut, and the left hand a top-down pinch of the nut where it comes to rest. -->
<mujoco model="impact_nut">
  <compiler angle="radian" meshdir="." />
  <option timestep="0.002" cone="elliptic" impratio="10" integrator="implicitfast"/>
  <include file="../robot/robot.xml"/>
  <custom>
    <text name="arms_bt:arms" data="left right"/>
    <text name="arms_bt:objects" data="table tray impact fixture bolt nut catch"/>
    <text name="arms_bt:movable" data="impact nut"/>
    <text name="arms_bt:role:table" data="surface"/>
    <text name="arms_bt:role:tray" data="surface"/>
    <text name="arms_bt:role:catch" data="surface"/>
    <text name="arms_bt:role:impact" data="tool"/>
    <text name="arms_bt:role:fixture" data="fixture"/>
    <text name="arms_bt:role:bolt" data="fixture"/>
    <text name="arms_bt:role:nut" data="nut"/>
    <!-- the nut is threaded on the bolt (L holds nut-bolt while the thread holds it); freed, it slides down the
         catch and comes to rest on the table at the site nut_rest (what W_model predicts) -->
    <text name="arms_bt:thread:nut" data="bolt"/>
    <!-- joint values [rad] both arms start from -->
    <numeric name="arms_bt:home" data="0 0.6 0 1.9 0 0.6 0"/>
    <!-- x, y [m], yaw [rad] of the driver on the table: upright in this range, the right hand reaches the
         tool-use grasp of the handle (by IK) -->
    <numeric name="arms_bt:seed_range:impact" data="0.44 0.52 -0.42 -0.30 0.3 0.7"/>
    <!-- resting poses of the driver on the table: body orientation (w x y z) and height [m] of its frame
         (the barrel axis above the handle) in the world, found by letting it settle from the nominal pose.
         upright: on its battery; left_side / right_side: on the battery's and barrel's side (tilted 1.7 deg);
         trigger_down: on the back of the barrel and battery, the trigger 2 cm over the table (tilted 4 deg).
         Only upright leaves the handle's back (the trigger) open to the hand's approach. The sixth number of
         upright is its weight in the seeded draw: 2 of 5 seeds stand upright. -->
    <text name="arms_bt:pose_classes:impact" data="upright left_side right_side trigger_down"/>
    <numeric name="arms_bt:pose_class:impact:upright" data="1 0 0.00052 0 0.8709 2"/>
    <numeric name="arms_bt:pose_class:impact:left_side" data="0.69653 -0.71753 0 0 0.7279"/>
    <numeric name="arms_bt:pose_class:impact:right_side" data="0.69653 0.71753 0 0 0.7279"/>
    <numeric name="arms_bt:pose_class:impact:trigger_down" data="0.73101 0 -0.68237 0 0.7915"/>
    <!-- the tool's mechanism (arms_bt/physics/mechanisms.py) -->
    <!-- trigger travel [m] past which the socket runs, travel below which it stops, socket speed [rad/s] -->
    <numeric name="arms_bt:trigger:impact" data="0.006 0.005 18"/>
    <!-- engagement of the socket on the nut: axis angle [rad], lateral offset [m], float compression [m]
         to engage; the same three to stay engaged -->
    <numeric name="arms_bt:engage:impact" data="0.087 0.004 0.001 0.122 0.005 0.0003"/>
    <!-- rise [m] at which the nut leaves the thread -->
    <numeric name="arms_bt:thread_length:nut" data="0.018"/>
  </custom>

  <default>
    <default class="part">
      <geom condim="4" friction="1.0 0.05 0.002" solref="0.004 1" solimp="0.99 0.999 0.001" rgba="0.85 0.55 0.1 1"/>
    </default>
    <default class="steel">
      <geom condim="4" friction="0.8 0.02 0.002" rgba="0.7 0.7 0.72 1"/>
    </default>
    <default class="chute">
      <!-- the catch: its low friction wins (priority) so that the nut slides down its 15 degree floor -->
      <geom priority="1" friction="0.15 0.005 0.0001" rgba="0.35 0.35 0.6 1"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" mass="0"/>
    </default>
  </default>

  <worldbody>
    <light pos="0.4 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.9 0.9 0.9 1"/>
    <body name="table" pos="0.55 0 0.35">
      <geom name="table" type="box" size="0.4 0.7 0.35" rgba="0.6 0.45 0.3 1" friction="0.8 0.02 0.002"/>
      <site name="table_surface" pos="0 0 0.35" size="0.01"/>
    </body>
    <body name="tray" pos="0.58 0.36 0.705">
      <geom name="tray_floor" type="box" size="0.11 0.11 0.005" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_px" type="box" size="0.005 0.11 0.02" pos="0.105 0 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_nx" type="box" size="0.005 0.11 0.02" pos="-0.105 0 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_py" type="box" size="0.11 0.005 0.02" pos="0 0.105 0.025" rgba="0.3 0.5 0.3 1"/>
      <geom name="tray_wall_ny" type="box" size="0.11 0.005 0.02" pos="0 -0.105 0.025" rgba="0.3 0.5 0.3 1"/>
      <site name="tray_surface" pos="0 0 0.005" size="0.01"/>
    </body>

    <!-- The fixture: a post on the table with a horizontal bolt (80 mm, radius 7 mm) pointing at the robot. -->
    <body name="fixture" pos="0.87 -0.12 0.70">
      <geom name="fixture_post" type="box" size="0.03 0.05 0.12" pos="0 0 0.12" rgba="0.3 0.3 0.35 1"/>
      <body name="bolt" pos="-0.03 0 0.20">
        <!-- priority: its low friction (a freed nut slides off its end) wins over the nut's -->
        <geom name="bolt" class="steel" type="cylinder" fromto="0 0 0 -0.08 0 0" size="0.007" priority="1" friction="0.1 0.005 0.0001"/>
        <!-- z: the bolt's axis, out of the fixture -->
        <site name="bolt_tip" pos="-0.08 0 0" zaxis="-1 0 0" size="0.004" rgba="0 0 1 0.5"/>
      </body>
    </body>

    <!-- The catch: a chute on the table under the bolt's tip, its floor sloping down 15 degrees towards the
         robot, walled on three sides and open on the near one. The freed nut falls into it, slides down and
         off its near edge and comes to rest on the table, lying on a face, about 17 cm in front of the bolt's
         tip (x 0.59, y -0.14 in the tests), where a hand pinches it from above, clear of the bolt. Its floor is
         25 mm thick so that the falling nut (about 1.9 m/s, 4 mm a step) cannot pass through it; it stays
         2 cm clear of the driver in use. -->
    <!-- where the freed nut comes to rest (measured over seeds: about 15 cm in front of the bolt's tip), mostly on its outer face -->
    <site name="nut_rest" pos="0.615 -0.136 0.7065" zaxis="0 0 -1" size="0.006" rgba="1 1 0 0.3"/>
    <body name="catch" pos="0.7525 -0.12 0.725" euler="0 -0.2618 0">
      <geom name="catch_floor" class="chute" type="box" size="0.0825 0.1 0.0125" pos="0 0 0.0125" rgba="0.35 0.35 0.6 1"/>
      <geom name="catch_wall_px" class="chute" type="box" size="0.004 0.1 0.01" pos="0.0785 0 0.035" rgba="0.35 0.35 0.6 1"/>
      <geom name="catch_wall_py" class="chute" type="box" size="0.0825 0.004 0.01" pos="0 0.096 0.035" rgba="0.35 0.35 0.6 1"/>
      <geom name="catch_wall_ny" class="chute" type="box" size="0.0825 0.004 0.01" pos="0 -0.096 0.035" rgba="0.35 0.35 0.6 1"/>
      <site name="catch_surface" pos="0 0 0.025" size="0.01"/>
    </body>

    <!-- The nut. Its carrier is welded to the fixture (equality nut/hold) while the nut is on the thread;
         the nut turns (nut/turn) and rises along the bolt axis (nut/rise) only together (equality nut/thread).
         When the rise reaches the thread length the mechanism switches nut/hold off: the nut is free.
         Frame z: the bolt axis out of the fixture; origin: the nut's centre. -->
    <body name="nut/carrier" pos="0.7715 -0.12 0.90" zaxis="-1 0 0">
      <freejoint name="nut/carrier"/>
      <inertial pos="0 0 0" mass="0.005" diaginertia="1e-7 1e-7 1e-7"/>
      <body name="nut">
        <joint name="nut/rise" type="slide" axis="0 0 1" damping="0.5"/>
        <joint name="nut/turn" type="hinge" axis="0 0 1" frictionloss="0.08" damping="0.005" armature="1e-3" solreffriction="0.004 1" solimpfriction="0.999 0.9999 0.001"/>
        <!-- a hexagonal ring: six wall boxes, outer apothem 12 mm, inner 8.5 mm, around a 7 mm bolt -->
        <geom name="nut_0" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="0.01025 0 0" euler="0 0 0" mass="0.005"/>
        <geom name="nut_1" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="0.005125 0.008877 0" euler="0 0 1.047198" mass="0.005"/>
        <geom name="nut_2" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="-0.005125 0.008877 0" euler="0 0 2.094395" mass="0.005"/>
        <geom name="nut_3" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="-0.01025 0 0" euler="0 0 3.141593" mass="0.005"/>
        <geom name="nut_4" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="-0.005125 -0.008877 0" euler="0 0 4.188790" mass="0.005"/>
        <geom name="nut_5" class="steel" type="box" size="0.00175 0.0069 0.0065" pos="0.005125 -0.008877 0" euler="0 0 5.235988" mass="0.005"/>
        <!-- the outer face's centre, z out along the bolt axis: where the socket's seat goes -->
        <site name="nut" pos="0 0 0.0065" size="0.004" rgba="1 1 0 0.5"/>
      </body>
    </body>

    <!-- The impact driver, standing upright on its battery. Frame: origin on the barrel axis above the
         handle, x: the barrel towards the socket, z: up (the handle hangs along -z). -->
    <body name="impact" pos="0.42 -0.02 0.871">
      <freejoint name="impact"/>
      <geom name="impact/barrel" class="part" type="cylinder" fromto="-0.09 0 0 0.08 0 0" size="0.028" mass="0.35"/>
      <geom name="impact/nose" class="part" type="cylinder" fromto="0.08 0 0 0.10 0 0" size="0.018" mass="0.05" rgba="0.2 0.2 0.2 1"/>
      <geom name="impact/handle" class="part" type="box" size="0.016 0.016 0.055" pos="-0.04 0 -0.08" mass="0.10" rgba="0.2 0.2 0.2 1"/>
      <geom name="impact/battery" class="part" type="box" size="0.05 0.032 0.018" pos="-0.03 0 -0.153" mass="0.25" rgba="0.15 0.15 0.15 1"/>
      <!-- the tool-use grasp centre: the handle's middle, x: into the handle from its back (where the
           hand's approach goes), y: across the handle (the closing direction) -->
      <site name="impact/handle" pos="-0.04 0 -0.08" xyaxes="0 0 -1 0 1 0" size="0.005" rgba="0 1 0 0.4"/>
      <!-- The trigger: a spring-loaded plunger on the handle's back, pressed along +x into the handle -->
      <body name="impact/trigger" pos="-0.056 0 -0.08">
        <joint name="impact/trigger" type="slide" axis="1 0 0" range="0 0.008" stiffness="250" springref="-0.008"
               damping="0.5" armature="0.001" solreflimit="0.004 1"/>
        <geom name="impact/trigger" class="part" type="box" size="0.006 0.008 0.012" pos="-0.006 0 0" mass="0.01" rgba="0.9 0.1 0.1 1"/>
        <site name="impact/trigger" pos="-0.012 0 0" zaxis="1 0 0" size="0.004" rgba="1 0 0 0.5"/>
      </body>
      <!-- The socket: floats 0..30 mm into the nose on a damper (100 N s/m) with a weak return spring
           (20 N/m, preload 0.04 N), so that it takes the nut's whole rise without pushing back; spins about
           the barrel axis -->
      <body name="impact/socket" pos="0.10 0 0">
        <joint name="impact/socket_slide" type="slide" axis="-1 0 0" range="0 0.03" stiffness="20" springref="-0.002"
               damping="100" armature="0.001" solreflimit="0.004 1"/>
        <joint name="impact/socket" type="hinge" axis="-1 0 0" damping="0.002" armature="0.002"/>
        <!-- a cup: a solid back and a hexagonal ring (inner apothem 10.5 mm, outer 18.5 mm, 15 mm deep) whose
             bore takes the bolt's end; the ring's end face is the seat that presses on the nut -->
        <geom name="impact/socket" class="steel" type="cylinder" fromto="0 0 0 0.025 0 0" size="0.02" mass="0.028"/>
        <geom name="impact/socket_0" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 0.014500 0.000000" euler="0.000000 0 0" mass="0.002"/>
        <geom name="impact/socket_1" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 0.007250 0.012557" euler="1.047198 0 0" mass="0.002"/>
        <geom name="impact/socket_2" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 -0.007250 0.012557" euler="2.094395 0 0" mass="0.002"/>
        <geom name="impact/socket_3" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 -0.014500 0.000000" euler="3.141593 0 0" mass="0.002"/>
        <geom name="impact/socket_4" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 -0.007250 -0.012557" euler="4.188790 0 0" mass="0.002"/>
        <geom name="impact/socket_5" class="steel" type="box" size="0.0075 0.004 0.01068" pos="0.0325 0.007250 -0.012557" euler="5.235988 0 0" mass="0.002"/>
        <geom name="impact/socket_mark" class="visual" type="box" size="0.018 0.003 0.021" pos="0.02 0 0" rgba="0.9 0.1 0.1 1"/>
        <!-- the seat: the socket's end face, z out of the tool along the barrel axis -->
        <site name="impact/socket" pos="0.04 0 0" zaxis="1 0 0" size="0.004" rgba="1 0 1 0.5"/>
      </body>
    </body>
  </worldbody>

  <equality>
    <weld name="nut/hold" body1="nut/carrier" body2="fixture" solref="-50000 -300" solimp="0.99 0.999 0.0001"/>
    <!-- rise [m] = turn [rad] * pitch / 2pi, pitch 2 mm -->
    <joint name="nut/thread" joint1="nut/rise" joint2="nut/turn" polycoef="0 0.000318310 0 0 0" solref="0.004 1" solimp="0.99 0.999 0.0001"/>
    <!-- off the thread the nut is one rigid body on its carrier's free joint: the mechanism fixes the
         turn (and through the thread the rise) where the nut left the thread -->
    <joint name="nut/lock" joint1="nut/turn" polycoef="0 0 0 0 0" active="false" solref="0.004 1" solimp="0.99 0.999 0.0001"/>
    <!-- the socket turns the nut: active only while the socket is engaged (the mechanism sets the offset) -->
    <joint name="impact/drive" joint1="nut/turn" joint2="impact/socket" polycoef="0 1 0 0 0" active="false" solref="0.004 1" solimp="0.99 0.999 0.0001"/>
  </equality>

  <actuator>
    <velocity name="impact/socket_motor" joint="impact/socket" kv="0.05" ctrlrange="0 18"
              forcelimited="true" forcerange="-0.3 0.3"/>
  </actuator>
</mujoco>
