<!-- The two-link arm of dsmc.mujoco: dsmc.TwoLinkArm.standard()'s links (uniform 1 kg, 1 m rods:
     centre of mass 0.5 m from the joint, 1/12 kg m^2 about it) as MuJoCo bodies, in the vertical
     x-z plane with gravity along -z. Both hinges turn about -y, so q = 0 is the arm stretched out
     along +x and a positive angle lifts it (TwoLinkArm's convention: q1 from the horizontal, q2
     relative to link 1, counter-clockwise). Beyond TwoLinkArm: viscous damping and dry friction
     (frictionloss) at both joints, and torque limits (ctrlrange of the motors, gear 1, so ctrl is
     the joint torque in N m). The geoms are for viewing only: massless, no contacts. -->
<mujoco model="dsmc two-link arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="implicitfast" gravity="0 0 -9.81"/>
  <default>
    <joint type="hinge" axis="0 -1 0"/>
    <geom type="capsule" size="0.03" contype="0" conaffinity="0" density="0"/>
    <motor ctrllimited="true"/>
  </default>
  <worldbody>
    <light pos="0 -3 3" dir="0 1 -1"/>
    <body name="upper_arm">
      <joint name="shoulder" damping="0.5" frictionloss="0.2"/>
      <inertial pos="0.5 0 0" mass="1" diaginertia="0.08333333333333333 0.08333333333333333 0.08333333333333333"/>
      <geom fromto="0 0 0 1 0 0" rgba="0.2 0.4 0.8 1"/>
      <body name="forearm" pos="1 0 0">
        <joint name="elbow" damping="0.3" frictionloss="0.1"/>
        <inertial pos="0.5 0 0" mass="1" diaginertia="0.08333333333333333 0.08333333333333333 0.08333333333333333"/>
        <geom fromto="0 0 0 1 0 0" rgba="0.8 0.4 0.2 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder" joint="shoulder" ctrlrange="-60 60"/>
    <motor name="elbow" joint="elbow" ctrlrange="-30 30"/>
  </actuator>
</mujoco>
