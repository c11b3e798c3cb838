<!--
  Hexapod of SnnBench/HexapodTorque-v0 (the env's contract is the docstring of envs/hexapod_torque.py).

  A 0.6 x 0.24 x 0.08 m torso with six legs, 3.9 kg in all (torso 2.4 kg, each leg 0.25 kg).
  Each leg, from the torso out:
    shoulder yaw (hinge, +: foot forward), shoulder pitch (hinge, +: foot down),
    elbow (hinge, +: foot inward), wrist (passive spring slide along the shin, +: foot retracts).
  Every leg frame has its x axis pointing away from the torso, so the joint signs above hold
  for all six legs. Hinges: stiffness 40 N m/rad about the standing pose (qpos0), so zero torque
  stands; wrist slides: stiffness 800 N/m. 18 torque motors (shoulders and elbows), gear 6 N m.
  Only the robot against the floor collides (robot geoms: contype 1 conaffinity 0; floor: 0/1).
-->
<mujoco model="hexapod">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005"/>

  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <quality shadowsize="4096"/>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.1 0.15 0.25"
             width="64" height="64"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.22 0.26 0.3" rgb2="0.32 0.36 0.4"
             mark="edge" markrgb="0.7 0.7 0.7" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="1 1" texuniform="true" reflectance="0.05"/>
    <material name="torso" rgba="0.85 0.55 0.2 1" specular="0.3" shininess="0.4"/>
    <material name="head" rgba="0.15 0.15 0.15 1"/>
    <material name="leg" rgba="0.75 0.78 0.82 1" specular="0.3" shininess="0.4"/>
    <material name="shin" rgba="0.3 0.45 0.7 1" specular="0.3" shininess="0.4"/>
    <material name="toe" rgba="0.12 0.12 0.12 1"/>
  </asset>

  <default>
    <default class="hexapod">
      <geom type="capsule" contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001"/>
      <joint type="hinge" stiffness="40" damping="0.5" armature="0.005"/>
      <motor ctrlrange="-1 1" gear="6"/>
      <default class="coxa">
        <geom fromto="0 0 0 0.04 0 0" size="0.022" mass="0.04" material="leg"/>
        <joint axis="0 0 1" range="-0.8 0.8"/>
      </default>
      <default class="femur">
        <geom fromto="0 0 0 0.1 0 0" size="0.018" mass="0.1" material="leg"/>
        <joint axis="0 1 0" range="-1 1"/>
      </default>
      <default class="tibia">
        <geom fromto="0 0 0 0 0 -0.12" size="0.015" mass="0.07" material="shin"/>
        <joint axis="0 1 0" range="-1 1"/>
      </default>
      <default class="foot">
        <geom fromto="0 0 0.02 0 0 -0.03" size="0.01" mass="0.02" material="toe"/>
        <joint type="slide" axis="0 0 1" stiffness="800" damping="8" armature="0.02"
               range="-0.02 0.04"/>
      </default>
      <default class="toe">
        <geom type="sphere" size="0.02" pos="0 0 -0.03" mass="0.02" material="toe"/>
        <site type="sphere" size="0.021" pos="0 0 -0.03" rgba="0 0 0 0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <light name="sky" directional="true" pos="0 0 3" dir="0 0 -1" diffuse="0.3 0.3 0.3"
           specular="0 0 0" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="0" conaffinity="1"
          friction="1 0.005 0.0001"/>

    <body name="torso" pos="0 0 0.17" childclass="hexapod">
      <light name="spot" mode="trackcom" pos="0.4 -0.4 2" dir="-0.2 0.2 -1" diffuse="0.6 0.6 0.6"
             specular="0.2 0.2 0.2" cutoff="40" castshadow="true"/>
      <camera name="track" mode="trackcom" pos="0.7 -0.9 0.85"
              xyaxes="0.789 0.614 0 -0.367 0.472 0.802"/>
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.3 0.12 0.04" mass="2.4" material="torso"/>
      <geom name="head" type="sphere" pos="0.3 0 0.015" size="0.035" mass="0" material="head"
            contype="0"/>
      <site name="imu" pos="0 0 0" size="0.01" rgba="0 0 0 0"/>

      <body name="coxa_lf" pos="0.22 0.12 0" euler="0 0 1.0472">
        <joint name="yaw_lf" class="coxa" axis="0 0 -1"/>
        <geom class="coxa"/>
        <body name="femur_lf" pos="0.04 0 0">
          <joint name="pitch_lf" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_lf" pos="0.1 0 0">
            <joint name="elbow_lf" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_lf" pos="0 0 -0.12">
              <joint name="wrist_lf" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_lf" class="toe"/>
              <site name="toe_lf" class="toe"/>
            </body>
          </body>
        </body>
      </body>

      <body name="coxa_lm" pos="0 0.12 0" euler="0 0 1.5708">
        <joint name="yaw_lm" class="coxa" axis="0 0 -1"/>
        <geom class="coxa"/>
        <body name="femur_lm" pos="0.04 0 0">
          <joint name="pitch_lm" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_lm" pos="0.1 0 0">
            <joint name="elbow_lm" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_lm" pos="0 0 -0.12">
              <joint name="wrist_lm" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_lm" class="toe"/>
              <site name="toe_lm" class="toe"/>
            </body>
          </body>
        </body>
      </body>

      <body name="coxa_lr" pos="-0.22 0.12 0" euler="0 0 2.0944">
        <joint name="yaw_lr" class="coxa" axis="0 0 -1"/>
        <geom class="coxa"/>
        <body name="femur_lr" pos="0.04 0 0">
          <joint name="pitch_lr" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_lr" pos="0.1 0 0">
            <joint name="elbow_lr" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_lr" pos="0 0 -0.12">
              <joint name="wrist_lr" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_lr" class="toe"/>
              <site name="toe_lr" class="toe"/>
            </body>
          </body>
        </body>
      </body>

      <body name="coxa_rf" pos="0.22 -0.12 0" euler="0 0 -1.0472">
        <joint name="yaw_rf" class="coxa"/>
        <geom class="coxa"/>
        <body name="femur_rf" pos="0.04 0 0">
          <joint name="pitch_rf" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_rf" pos="0.1 0 0">
            <joint name="elbow_rf" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_rf" pos="0 0 -0.12">
              <joint name="wrist_rf" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_rf" class="toe"/>
              <site name="toe_rf" class="toe"/>
            </body>
          </body>
        </body>
      </body>

      <body name="coxa_rm" pos="0 -0.12 0" euler="0 0 -1.5708">
        <joint name="yaw_rm" class="coxa"/>
        <geom class="coxa"/>
        <body name="femur_rm" pos="0.04 0 0">
          <joint name="pitch_rm" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_rm" pos="0.1 0 0">
            <joint name="elbow_rm" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_rm" pos="0 0 -0.12">
              <joint name="wrist_rm" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_rm" class="toe"/>
              <site name="toe_rm" class="toe"/>
            </body>
          </body>
        </body>
      </body>

      <body name="coxa_rr" pos="-0.22 -0.12 0" euler="0 0 -2.0944">
        <joint name="yaw_rr" class="coxa"/>
        <geom class="coxa"/>
        <body name="femur_rr" pos="0.04 0 0">
          <joint name="pitch_rr" class="femur"/>
          <geom class="femur"/>
          <body name="tibia_rr" pos="0.1 0 0">
            <joint name="elbow_rr" class="tibia"/>
            <geom class="tibia"/>
            <body name="foot_rr" pos="0 0 -0.12">
              <joint name="wrist_rr" class="foot"/>
              <geom class="foot"/>
              <geom name="toe_rr" class="toe"/>
              <site name="toe_rr" class="toe"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="yaw_lf" joint="yaw_lf" class="hexapod"/>
    <motor name="pitch_lf" joint="pitch_lf" class="hexapod"/>
    <motor name="elbow_lf" joint="elbow_lf" class="hexapod"/>
    <motor name="yaw_lm" joint="yaw_lm" class="hexapod"/>
    <motor name="pitch_lm" joint="pitch_lm" class="hexapod"/>
    <motor name="elbow_lm" joint="elbow_lm" class="hexapod"/>
    <motor name="yaw_lr" joint="yaw_lr" class="hexapod"/>
    <motor name="pitch_lr" joint="pitch_lr" class="hexapod"/>
    <motor name="elbow_lr" joint="elbow_lr" class="hexapod"/>
    <motor name="yaw_rf" joint="yaw_rf" class="hexapod"/>
    <motor name="pitch_rf" joint="pitch_rf" class="hexapod"/>
    <motor name="elbow_rf" joint="elbow_rf" class="hexapod"/>
    <motor name="yaw_rm" joint="yaw_rm" class="hexapod"/>
    <motor name="pitch_rm" joint="pitch_rm" class="hexapod"/>
    <motor name="elbow_rm" joint="elbow_rm" class="hexapod"/>
    <motor name="yaw_rr" joint="yaw_rr" class="hexapod"/>
    <motor name="pitch_rr" joint="pitch_rr" class="hexapod"/>
    <motor name="elbow_rr" joint="elbow_rr" class="hexapod"/>
  </actuator>

  <sensor>
    <velocimeter name="torso_velocimeter" site="imu"/>
    <gyro name="torso_gyro" site="imu"/>
    <accelerometer name="torso_accelerometer" site="imu"/>
    <force name="toe_force_lf" site="toe_lf"/>
    <force name="toe_force_lm" site="toe_lm"/>
    <force name="toe_force_lr" site="toe_lr"/>
    <force name="toe_force_rf" site="toe_rf"/>
    <force name="toe_force_rm" site="toe_rm"/>
    <force name="toe_force_rr" site="toe_rr"/>
    <torque name="toe_torque_lf" site="toe_lf"/>
    <torque name="toe_torque_lm" site="toe_lm"/>
    <torque name="toe_torque_lr" site="toe_lr"/>
    <torque name="toe_torque_rf" site="toe_rf"/>
    <torque name="toe_torque_rm" site="toe_rm"/>
    <torque name="toe_torque_rr" site="toe_rr"/>
  </sensor>
</mujoco>
