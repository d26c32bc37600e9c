<!--
  HUNTER (Hanyang UNiversity TEtrapod Robot), the simplified simulation model of
  "Control for Quadruped Robots in Trotting on Horizontal and Slanted Surfaces".
  Robot only; the ground is added by scene.xml or by hunter_env/world/model.py (terrain courses).
  Units: SI, angles in radians. Model card: hunter_env/assets/README.md.

  Frame: x forward, y left, z up. Legs: FL, FR, HL, HR (fore/hind, left/right), each with
  hip abduction (about x), hip pitch (about y) and knee (about y); the knee points backward.
  The kinematic foot point is the centre of the foot sphere (site *_foot).
-->
<mujoco model="hunter">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>

  <default>
    <default class="hunter">
      <joint damping="0.5" armature="0.02" frictionloss="0.1"/>
      <position kp="1000" kv="12"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-0.6 0.6"/>
        <position ctrlrange="-0.6 0.6" forcerange="-40 40"/>
      </default>
      <default class="hip">
        <joint axis="0 1 0" range="-1.2 2.2"/>
        <position ctrlrange="-1.2 2.2" forcerange="-80 80"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2.7 -0.2"/>
        <position ctrlrange="-2.7 -0.2" forcerange="-100 100"/>
      </default>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <!-- Contact parameters of every collision geom and of scene.xml's floor: ContactParams'
             defaults (a test checks they agree); hunter_env/world/model.py sets them from
             ContactParams on the robot and on every terrain geom when it builds a model. -->
        <geom group="3" contype="1" conaffinity="0" density="0" condim="3"
              friction="0.6 0.005 0.0001" solref="0.012555875118843767 1" solimp="0.99 0.99 0.001 0.5 2"/>
        <default class="foot">
          <geom type="sphere" size="0.02"/>
        </default>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="spotlight" mode="targetbodycom" target="trunk" pos="0 -2 4" diffuse="0.8 0.8 0.8"/>
    <body name="trunk" pos="0 0 0.445" childclass="hunter">
      <freejoint name="root"/>
      <inertial pos="0.0188 0 0" mass="15.6" diaginertia="0.0899 0.4719 0.5358"/>
      <geom name="trunk_visual" class="visual" type="box" size="0.3 0.115 0.055" rgba="0.2 0.3 0.6 1"/>
      <geom name="trunk_collision" class="collision" type="box" size="0.3 0.115 0.055"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <camera name="track" mode="trackcom" pos="0.3 -2.2 0.6" xyaxes="1 0 0 0 0.25 1"/>

      <!-- Fore left -->
      <body name="FL_hip" pos="0.25 0.115 0">
        <inertial pos="0 0.02 0" mass="0.6" diaginertia="0.0006 0.0006 0.0006"/>
        <joint name="FL_abduction" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.035 0.02" euler="1.5708 0 0" pos="0 0.02 0" rgba="0.4 0.4 0.4 1"/>
        <body name="FL_thigh" pos="0 0.035 0">
          <inertial pos="0 0 -0.1" mass="0.9" diaginertia="0.0060 0.0060 0.0004"/>
          <joint name="FL_hip" class="hip"/>
          <geom class="visual" size="0.022" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
          <geom name="FL_knee_collision" class="collision" type="sphere" size="0.025" pos="0 0 -0.25"/>
          <body name="FL_shank" pos="0 0 -0.25">
            <inertial pos="0 0 -0.11" mass="0.35" diaginertia="0.0019 0.0019 0.0001"/>
            <joint name="FL_knee" class="knee"/>
            <geom class="visual" size="0.015" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
            <body name="FL_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.25" diaginertia="0.00004 0.00004 0.00004"/>
              <geom name="FL_foot" class="foot"/>
              <geom class="visual" type="sphere" size="0.02" rgba="0.1 0.1 0.1 1"/>
              <site name="FL_foot" size="0.005"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Fore right -->
      <body name="FR_hip" pos="0.25 -0.115 0">
        <inertial pos="0 -0.02 0" mass="0.6" diaginertia="0.0006 0.0006 0.0006"/>
        <joint name="FR_abduction" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.035 0.02" euler="1.5708 0 0" pos="0 -0.02 0" rgba="0.4 0.4 0.4 1"/>
        <body name="FR_thigh" pos="0 -0.035 0">
          <inertial pos="0 0 -0.1" mass="0.9" diaginertia="0.0060 0.0060 0.0004"/>
          <joint name="FR_hip" class="hip"/>
          <geom class="visual" size="0.022" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
          <geom name="FR_knee_collision" class="collision" type="sphere" size="0.025" pos="0 0 -0.25"/>
          <body name="FR_shank" pos="0 0 -0.25">
            <inertial pos="0 0 -0.11" mass="0.35" diaginertia="0.0019 0.0019 0.0001"/>
            <joint name="FR_knee" class="knee"/>
            <geom class="visual" size="0.015" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
            <body name="FR_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.25" diaginertia="0.00004 0.00004 0.00004"/>
              <geom name="FR_foot" class="foot"/>
              <geom class="visual" type="sphere" size="0.02" rgba="0.1 0.1 0.1 1"/>
              <site name="FR_foot" size="0.005"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Hind left -->
      <body name="HL_hip" pos="-0.25 0.115 0">
        <inertial pos="0 0.02 0" mass="0.6" diaginertia="0.0006 0.0006 0.0006"/>
        <joint name="HL_abduction" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.035 0.02" euler="1.5708 0 0" pos="0 0.02 0" rgba="0.4 0.4 0.4 1"/>
        <body name="HL_thigh" pos="0 0.035 0">
          <inertial pos="0 0 -0.1" mass="0.9" diaginertia="0.0060 0.0060 0.0004"/>
          <joint name="HL_hip" class="hip"/>
          <geom class="visual" size="0.022" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
          <geom name="HL_knee_collision" class="collision" type="sphere" size="0.025" pos="0 0 -0.25"/>
          <body name="HL_shank" pos="0 0 -0.25">
            <inertial pos="0 0 -0.11" mass="0.35" diaginertia="0.0019 0.0019 0.0001"/>
            <joint name="HL_knee" class="knee"/>
            <geom class="visual" size="0.015" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
            <body name="HL_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.25" diaginertia="0.00004 0.00004 0.00004"/>
              <geom name="HL_foot" class="foot"/>
              <geom class="visual" type="sphere" size="0.02" rgba="0.1 0.1 0.1 1"/>
              <site name="HL_foot" size="0.005"/>
            </body>
          </body>
        </body>
      </body>

      <!-- Hind right -->
      <body name="HR_hip" pos="-0.25 -0.115 0">
        <inertial pos="0 -0.02 0" mass="0.6" diaginertia="0.0006 0.0006 0.0006"/>
        <joint name="HR_abduction" class="abduction"/>
        <geom class="visual" type="cylinder" size="0.035 0.02" euler="1.5708 0 0" pos="0 -0.02 0" rgba="0.4 0.4 0.4 1"/>
        <body name="HR_thigh" pos="0 -0.035 0">
          <inertial pos="0 0 -0.1" mass="0.9" diaginertia="0.0060 0.0060 0.0004"/>
          <joint name="HR_hip" class="hip"/>
          <geom class="visual" size="0.022" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
          <geom name="HR_knee_collision" class="collision" type="sphere" size="0.025" pos="0 0 -0.25"/>
          <body name="HR_shank" pos="0 0 -0.25">
            <inertial pos="0 0 -0.11" mass="0.35" diaginertia="0.0019 0.0019 0.0001"/>
            <joint name="HR_knee" class="knee"/>
            <geom class="visual" size="0.015" fromto="0 0 0 0 0 -0.25" rgba="0.7 0.7 0.7 1"/>
            <body name="HR_foot" pos="0 0 -0.25">
              <inertial pos="0 0 0" mass="0.25" diaginertia="0.00004 0.00004 0.00004"/>
              <geom name="HR_foot" class="foot"/>
              <geom class="visual" type="sphere" size="0.02" rgba="0.1 0.1 0.1 1"/>
              <site name="HR_foot" size="0.005"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FL_abduction" joint="FL_abduction" class="abduction"/>
    <position name="FL_hip" joint="FL_hip" class="hip"/>
    <position name="FL_knee" joint="FL_knee" class="knee"/>
    <position name="FR_abduction" joint="FR_abduction" class="abduction"/>
    <position name="FR_hip" joint="FR_hip" class="hip"/>
    <position name="FR_knee" joint="FR_knee" class="knee"/>
    <position name="HL_abduction" joint="HL_abduction" class="abduction"/>
    <position name="HL_hip" joint="HL_hip" class="hip"/>
    <position name="HL_knee" joint="HL_knee" class="knee"/>
    <position name="HR_abduction" joint="HR_abduction" class="abduction"/>
    <position name="HR_hip" joint="HR_hip" class="hip"/>
    <position name="HR_knee" joint="HR_knee" class="knee"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_acc" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <velocimeter name="imu_vel" site="imu"/>
  </sensor>

  <!-- home: feet 0.425 m below the hips (sphere centres; soles 0.445 m), Table I nominal height -->
  <keyframe>
    <key name="home"
         qpos="0 0 0.445 1 0 0 0
               0 0.5548 -1.1097  0 0.5548 -1.1097  0 0.5548 -1.1097  0 0.5548 -1.1097"
         ctrl="0 0.5548 -1.1097  0 0.5548 -1.1097  0 0.5548 -1.1097  0 0.5548 -1.1097"/>
  </keyframe>
</mujoco>
