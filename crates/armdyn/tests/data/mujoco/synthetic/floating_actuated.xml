<!-- armdyn's own test model (not from Menagerie): a free-floating torso with actuated one-axis
     joints beside a ball joint, for the actuators, springs and keyframes of a model with
     multi-dof joints. A position actuator with dampratio and a gear on a hinge (its kv from the
     inertia the joint sees at qpos0, with the free base and every other joint free), a velocity
     actuator with a forcerange on a slide, a general affine actuator on a sprung hinge
     (stiffness, springref, degrees-free radians), a ball joint with none, a motor under it on a
     hinge with actuatorfrcrange, gravcomp on the free body, the ball-jointed one and a hinged
     one, and a keyframe that moves and turns the torso. -->
<mujoco model="floating_actuated">
  <compiler angle="radian"/>
  <worldbody>
    <body name="torso" pos="0.2 -0.1 0.8" quat="0.9 0.1 -0.2 0.3" gravcomp="0.5">
      <freejoint name="root"/>
      <inertial pos="0.03 -0.01 0.02" quat="0.8 0.1 -0.3 0.2" mass="4.0" diaginertia="0.12 0.1 0.07"/>
      <body name="thigh" pos="0.1 0.12 -0.05" euler="0.2 -0.1 0.3">
        <joint name="hip" axis="0 1 0.2" range="-1.5 1.5" damping="0.3" armature="0.02"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.03" mass="0.9"/>
        <body name="shin" pos="0 0 -0.25" gravcomp="0.3">
          <joint name="knee" axis="1 0 0" stiffness="4.0" springref="0.3" armature="0.01"/>
          <inertial pos="0 0.01 -0.1" mass="0.5" diaginertia="0.006 0.005 0.001"/>
          <body name="foot" pos="0 0 -0.2">
            <joint name="ankle" type="slide" axis="0 0.3 1" range="-0.05 0.05"/>
            <inertial pos="0 0 -0.02" mass="0.2" diaginertia="0.0004 0.0004 0.0002"/>
          </body>
        </body>
      </body>
      <body name="head" pos="-0.05 0 0.15" gravcomp="1">
        <joint name="neck" type="ball" pos="0 0 -0.02" armature="0.01"/>
        <inertial pos="0 0.02 0.05" mass="0.8" diaginertia="0.004 0.003 0.002"/>
        <body name="jaw" pos="0.04 0 0.02">
          <joint name="jaw" axis="0 1 0" range="-0.4 0.2" actuatorfrcrange="-0.6 0.6"/>
          <inertial pos="0.03 0 -0.01" mass="0.15" diaginertia="0.0003 0.0002 0.0002"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="jaw_motor" joint="jaw" gear="1.5" ctrlrange="-1 1"/>
    <position name="hip_servo" joint="hip" kp="30" dampratio="0.7" gear="2" ctrlrange="-0.7 0.7"/>
    <velocity name="ankle_damper" joint="ankle" kv="5" forcerange="-2 2"/>
    <general name="knee_affine" joint="knee" gainprm="3 0.5 0.2" biasprm="0.4 -2 -0.3" gaintype="affine" biastype="affine" ctrlrange="-2 2"/>
  </actuator>
  <keyframe>
    <key name="crouch" qpos="0.1 0.2 0.6 0.8 0.2 -0.4 0.4  0.5 -0.8 0.02  0.9 0 0.3 -0.3  -0.1"
         qvel="0.5 -0.2 0.1 0.3 0.2 -0.4  0.1 0 0  0.2 0.1 0  0"
         ctrl="0.3 0.4 -0.1 1"/>
    <key name="rest"/>
  </keyframe>
</mujoco>
