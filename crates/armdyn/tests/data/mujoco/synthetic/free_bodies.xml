<!-- armdyn's own test model (not from Menagerie): two free bodies in the world, one written as
     <joint type="free"> and one as <freejoint/>, a ball-jointed child with its anchor away from
     the body origin and armature from its childclass, a hinge below it, and bodies rotated in
     their parents. (Armature on a free joint acts on MuJoCo's world-axis velocities, which
     armdyn's loader refuses.) -->
<mujoco model="free_bodies">
  <compiler angle="radian"/>
  <default>
    <default class="heavy">
      <joint armature="0.03"/>
    </default>
  </default>
  <worldbody>
    <body name="torso" pos="0.3 -0.2 1.0" quat="0.7 0.1 0.2 -0.4">
      <joint name="root" type="free"/>
      <inertial pos="0.05 -0.02 0.01" quat="0.9 -0.1 0.3 0.2" mass="5.0" diaginertia="0.2 0.15 0.09"/>
      <body name="upper" pos="0.1 0.15 -0.05" euler="0.3 -0.2 0.5" childclass="heavy">
        <joint name="hip" type="ball" pos="0 0 0.04"/>
        <geom type="cylinder" fromto="0 0 0 0 0.02 -0.3" size="0.04" mass="1.2"/>
        <body name="lower" pos="0 0.02 -0.3">
          <joint name="knee" axis="1 0.2 0"/>
          <inertial pos="0 0 -0.12" mass="0.7" diaginertia="0.01 0.009 0.002"/>
        </body>
      </body>
    </body>
    <body name="ball" pos="-1 0.5 0.5">
      <freejoint name="ball_root"/>
      <geom type="ellipsoid" size="0.1 0.15 0.2" density="800"/>
    </body>
  </worldbody>
</mujoco>
