<!-- One 7-DOF arm with a two-finger parallel gripper, after the Barrett WAM:
     upper arm 0.55 m, forearm 0.3 m, elbow offset 0.045 m, WAM joint limits.
     Collision geometry is primitives only (capsules, spheres, boxes) so that
     MuJoCo and coal check the same shapes. Attached twice by robot.xml. -->
<mujoco model="wam_arm">
  <compiler angle="radian"/>
  <default>
    <default class="arm">
      <joint damping="2" armature="0.05" limited="true"/>
      <geom type="capsule" rgba="0.75 0.75 0.8 1" condim="3" contype="1" conaffinity="1" density="800"/>
      <position kp="600" kv="60" forcelimited="true" forcerange="-150 150"/>
      <default class="wrist">
        <joint damping="0.5" armature="0.02"/>
        <position kp="150" kv="12" forcerange="-40 40"/>
      </default>
      <default class="pad">
        <geom type="box" rgba="0.2 0.2 0.25 1" condim="4" friction="1.5 0.02 0.002"
              solref="0.004 1" solimp="0.95 0.99 0.001" density="1000"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base">
      <body name="link1" gravcomp="1">
        <joint name="j1" class="arm" axis="0 0 1" range="-2.6 2.6"/>
        <geom name="shoulder" class="arm" type="sphere" size="0.075" pos="0 0 0"/>
        <body name="link2" gravcomp="1">
          <joint name="j2" class="arm" axis="0 1 0" range="-2.0 2.0"/>
            <inertial pos="0 0 0" mass="1.0" diaginertia="0.004 0.004 0.004"/>
          <body name="link3" gravcomp="1">
            <joint name="j3" class="arm" axis="0 0 1" range="-2.8 2.8"/>
            <geom name="upper_arm" class="arm" fromto="0 0 0.14 0 0 0.47" size="0.055"/>
            <body name="link4" pos="0.045 0 0.55" gravcomp="1">
              <joint name="j4" class="arm" axis="0 1 0" range="-0.9 3.1"/>
              <geom name="elbow" class="arm" type="sphere" size="0.06" pos="-0.02 0 0"/>
              <body name="link5" pos="-0.045 0 0" gravcomp="1">
                <joint name="j5" class="wrist" axis="0 0 1" range="-4.76 1.24"/>
                <geom name="forearm" class="arm" fromto="0 0 0.08 0 0 0.235" size="0.045"/>
                <body name="link6" pos="0 0 0.3" gravcomp="1">
                  <joint name="j6" class="wrist" axis="0 1 0" range="-1.6 1.6"/>
                    <inertial pos="0 0 0" mass="0.3" diaginertia="0.0005 0.0005 0.0005"/>
                  <body name="link7" gravcomp="1">
                    <joint name="j7" class="wrist" axis="0 0 1" range="-3.0 3.0"/>
                    <geom name="palm" class="arm" type="box" size="0.035 0.07 0.025" pos="0 0 0.08"/>
                    <site name="grasp" pos="0 0 0.165" size="0.01" rgba="1 0 0 0.5"/>
                    <body name="finger_a" pos="0 0 0.105" gravcomp="1">
                      <joint name="finger_a" class="arm" type="slide" axis="0 1 0" range="0 0.05" damping="5" armature="0.01"/>
                      <geom name="pad_a" class="pad" size="0.012 0.006 0.04" pos="0 0.006 0.04"/>
                    </body>
                    <body name="finger_b" pos="0 0 0.105" gravcomp="1">
                      <joint name="finger_b" class="arm" type="slide" axis="0 -1 0" range="0 0.05" damping="5" armature="0.01"/>
                      <geom name="pad_b" class="pad" size="0.012 0.006 0.04" pos="0 -0.006 0.04"/>
                    </body>
                    <!-- The trigger finger (the Barrett hand's third finger, reduced to a plunger): slides
                         out of the palm centre along the approach direction (the grasp site's +z) between
                         the two pads, driven on its own. Retracted (q = 0) its pad face is 6 mm above the
                         palm top, 54 mm short of the grasp site; fully out (q = 0.06) 6 mm past it, so that it still
                         presses the trigger of a tool held up to 2 cm further out than planned. -->
                    <body name="trigger" pos="0 0 0.105" gravcomp="1">
                      <joint name="trigger" class="arm" type="slide" axis="0 0 1" range="0 0.06" damping="3" armature="0.01"/>
                      <geom name="trigger_pad" class="pad" size="0.008 0.008 0.003" pos="0 0 0.003"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- the two fingers of one hand are neighbours: they may touch when closed empty -->
    <exclude body1="finger_a" body2="finger_b"/>
    <!-- the trigger finger runs between the closed pads -->
    <exclude body1="trigger" body2="finger_a"/>
    <exclude body1="trigger" body2="finger_b"/>
  </contact>

  <equality>
    <joint name="fingers" joint1="finger_a" joint2="finger_b" polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="j1" class="arm" joint="j1" ctrlrange="-2.6 2.6"/>
    <position name="j2" class="arm" joint="j2" ctrlrange="-2.0 2.0"/>
    <position name="j3" class="arm" joint="j3" ctrlrange="-2.8 2.8"/>
    <position name="j4" class="arm" joint="j4" ctrlrange="-0.9 3.1"/>
    <position name="j5" class="wrist" joint="j5" ctrlrange="-4.76 1.24"/>
    <position name="j6" class="wrist" joint="j6" ctrlrange="-1.6 1.6"/>
    <position name="j7" class="wrist" joint="j7" ctrlrange="-3.0 3.0"/>
    <position name="grip" joint="finger_a" kp="4000" kv="40" ctrlrange="0 0.05" forcelimited="true" forcerange="-60 60"/>
    <!-- pushes with at most 8 N: 2x the trigger spring at full travel (impact_nut.xml) -->
    <position name="trigger" joint="trigger" kp="1000" kv="20" ctrlrange="0 0.06" forcelimited="true" forcerange="-8 8"/>
  </actuator>
</mujoco>
