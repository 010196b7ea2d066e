<!-- armdyn's own test model (not from Menagerie): ball joints on a fixed base, with anchors away
     from the body origin, a hinge and a ball in one body (MuJoCo refuses a rotation after a ball), rotated bodies, armature, ref, degrees
     (MJCF's default) and inertia from primitive geoms. -->
<mujoco model="ball_arm">
  <option gravity="0.3 -0.2 -9.81"/>
  <default>
    <joint armature="0.02"/>
  </default>
  <worldbody>
    <body name="base" pos="0.1 0 0.2" euler="10 0 20">
      <inertial pos="0 0 0.05" mass="1.5" diaginertia="0.01 0.012 0.008"/>
      <joint name="yaw" axis="0 0 1" ref="15"/>
      <body name="shoulder" pos="0 0.05 0.3" quat="0.9 0.1 -0.2 0.3">
        <joint name="shoulder_ball" type="ball" pos="0 0 -0.04" range="0 60"/>
        <inertial pos="0.02 -0.01 0.15" quat="0.8 0.2 0.1 -0.3" mass="2.0" diaginertia="0.03 0.025 0.006"/>
        <body name="elbow" pos="0 0 0.35" euler="0 30 0">
          <joint name="elbow_hinge" axis="0.3 1 0.1" pos="0.01 0 0.02"/>
          <joint name="elbow_ball" type="ball" armature="0.05"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 0.3" size="0.03" density="1100"/>
          <body name="wrist" pos="0.02 0 0.3">
            <joint name="wrist_slide" type="slide" axis="0 0 1"/>
            <joint name="wrist_ball" type="ball" pos="0.01 0.02 0"/>
            <geom type="box" size="0.03 0.02 0.05" pos="0 0 0.05" mass="0.4"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
