<mujoco model="biped12">
  <!-- A generic 12-leg-DoF biped (1.0 m, ~24 kg), written for bipedlab's import tests and examples. -->
  <compiler angle="radian"/>
  <default>
    <joint damping="0.1" limited="true"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="80"/>
    <geom contype="0" conaffinity="0" rgba="0.6 0.65 0.7 1"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="pelvis" pos="0 0 0.75">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="6" diaginertia="0.0384 0.0184 0.0433"/>
      <geom type="box" size="0.075 0.125 0.06"/>
      <body name="torso" pos="0 0 0.06">
        <joint name="waist_yaw" axis="0 0 1" range="-0.8 0.8"/>
        <inertial pos="0 0 0.175" mass="8" diaginertia="0.1339 0.0967 0.0673"/>
        <geom type="box" size="0.075 0.14 0.175" pos="0 0 0.175"/>
      </body>
      <body name="l_hip_yaw_link" pos="0 0.08 -0.08">
        <joint name="l_hip_yaw" axis="0 0 1" range="-0.6 0.6"/>
        <inertial pos="0 0 0" mass="0.6" diaginertia="0.00025 0.00025 0.00025"/>
        <body name="l_hip_roll_link" pos="0 0 0">
          <!-- the hip roll axis sits 4 cm below the body origin: tests the joint-offset import -->
          <joint name="l_hip_roll" axis="1 0 0" pos="0 0 -0.04" range="-0.5 0.5"/>
          <inertial pos="0 0 -0.04" mass="0.6" diaginertia="0.00025 0.00025 0.00025"/>
        <body name="l_thigh" pos="0 0 -0.04">
          <inertial pos="0 0 -0.15" mass="2.5" diaginertia="0.0198 0.0198 0.0020"/>
          <joint name="l_hip_pitch" axis="0 1 0" range="-1.6 0.6"/>
          <geom type="box" size="0.035 0.035 0.15" pos="0 0 -0.15"/>
          <body name="l_shank" pos="0 0 -0.3">
            <joint name="l_knee" axis="0 1 0" range="0 2.2"/>
            <inertial pos="0 0 -0.15" mass="1.8" diaginertia="0.0140 0.0140 0.0011"/>
            <geom type="box" size="0.03 0.03 0.15" pos="0 0 -0.15"/>
            <body name="l_ankle_link" pos="0 0 -0.28">
              <joint name="l_ankle_pitch" axis="0 1 0" pos="0 0 -0.02" range="-1 1"/>
              <inertial pos="0 0 -0.02" mass="0.3" diaginertia="0.00008 0.00008 0.00008"/>
              <body name="l_foot" pos="0 0 -0.02">
                <joint name="l_ankle_roll" axis="1 0 0" range="-0.5 0.5"/>
                <inertial pos="0.02 0 -0.03" mass="0.7" diaginertia="0.00057 0.00198 0.00236"/>
                <geom type="box" size="0.09 0.045 0.02" pos="0.02 0 -0.03"/>
                <site name="l_sole" pos="0.02 0 -0.05"/>
              </body>
            </body>
          </body>
        </body>
        </body>
      </body>
      <body name="r_hip_yaw_link" pos="0 -0.08 -0.08">
        <joint name="r_hip_yaw" axis="0 0 1" range="-0.6 0.6"/>
        <inertial pos="0 0 0" mass="0.6" diaginertia="0.00025 0.00025 0.00025"/>
        <body name="r_hip_roll_link" pos="0 0 0">
          <!-- the hip roll axis sits 4 cm below the body origin: tests the joint-offset import -->
          <joint name="r_hip_roll" axis="1 0 0" pos="0 0 -0.04" range="-0.5 0.5"/>
          <inertial pos="0 0 -0.04" mass="0.6" diaginertia="0.00025 0.00025 0.00025"/>
        <body name="r_thigh" pos="0 0 -0.04">
          <inertial pos="0 0 -0.15" mass="2.5" diaginertia="0.0198 0.0198 0.0020"/>
          <joint name="r_hip_pitch" axis="0 1 0" range="-1.6 0.6"/>
          <geom type="box" size="0.035 0.035 0.15" pos="0 0 -0.15"/>
          <body name="r_shank" pos="0 0 -0.3">
            <joint name="r_knee" axis="0 1 0" range="0 2.2"/>
            <inertial pos="0 0 -0.15" mass="1.8" diaginertia="0.0140 0.0140 0.0011"/>
            <geom type="box" size="0.03 0.03 0.15" pos="0 0 -0.15"/>
            <body name="r_ankle_link" pos="0 0 -0.28">
              <joint name="r_ankle_pitch" axis="0 1 0" pos="0 0 -0.02" range="-1 1"/>
              <inertial pos="0 0 -0.02" mass="0.3" diaginertia="0.00008 0.00008 0.00008"/>
              <body name="r_foot" pos="0 0 -0.02">
                <joint name="r_ankle_roll" axis="1 0 0" range="-0.5 0.5"/>
                <inertial pos="0.02 0 -0.03" mass="0.7" diaginertia="0.00057 0.00198 0.00236"/>
                <geom type="box" size="0.09 0.045 0.02" pos="0.02 0 -0.03"/>
                <site name="r_sole" pos="0.02 0 -0.05"/>
              </body>
            </body>
          </body>
        </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="waist_yaw" joint="waist_yaw"/>
    <motor name="l_hip_yaw" joint="l_hip_yaw"/>
    <motor name="l_hip_roll" joint="l_hip_roll"/>
    <motor name="l_hip_pitch" joint="l_hip_pitch"/>
    <motor name="l_knee" joint="l_knee"/>
    <motor name="l_ankle_pitch" joint="l_ankle_pitch"/>
    <motor name="l_ankle_roll" joint="l_ankle_roll"/>
    <motor name="r_hip_yaw" joint="r_hip_yaw"/>
    <motor name="r_hip_roll" joint="r_hip_roll"/>
    <motor name="r_hip_pitch" joint="r_hip_pitch"/>
    <motor name="r_knee" joint="r_knee"/>
    <motor name="r_ankle_pitch" joint="r_ankle_pitch"/>
    <motor name="r_ankle_roll" joint="r_ankle_roll"/>
  </actuator>
  <sensor>
    <force name="l_sole_force" site="l_sole"/><torque name="l_sole_torque" site="l_sole"/>
    <force name="r_sole_force" site="r_sole"/><torque name="r_sole_torque" site="r_sole"/>
  </sensor>
</mujoco>
