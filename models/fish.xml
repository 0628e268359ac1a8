<!--
  fishmj robotic fish: one rigid hull that swims in the horizontal plane (3 DOF: x, y, yaw).

  Length 0.80 m nose to caudal-fin tip: ellipsoid hull 0.60 m long (semi-axes 0.30 x 0.07 x 0.1125 m,
  i.e. 0.14 m wide, 0.225 m tall), peduncle and forked caudal fin 0.20 m.
  Mass 9.9 kg: the hull displaces 4/3 pi 0.30*0.07*0.1125 m^3 = 9.9 L of water (neutrally buoyant),
  and 9.9 kg is Table 1's surge inertia m11. Yaw inertia 3.03 kg m^2 = m33 (m11+m22)/m22, what the
  exact twin needs. fishmj.mjcf overwrites mass, inertia and the fluid geom per plant variant
  (the exact twin, or the calibrated values in calibration.json); the numbers here are the twin's.

  Frames: body x forward, y to port, z up; the body origin is the centre of mass and of the hull.
  Geom groups (Menagerie style): 2 visual, 3 collision, 5 fluid ellipsoid (hidden).
-->
<mujoco model="fishmj_fish">
  <default>
    <default class="fish">
      <joint damping="0" armature="0" limited="false"/>
      <site group="5" size="0.01"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0" density="0" material="skin"/>
        <default class="fin">
          <geom type="ellipsoid" material="fin"/>
        </default>
      </default>
      <!-- Collision: one ellipsoid centred in the swimming plane, taller than wide, so the
           smallest separating direction of two overlapping fish (the contact normal) lies in
           that plane, where the x/y/yaw joints act, even for fish crossed on top of each other.
           Frictionless (wet skin), soft (time constant 0.25 s, critically damped: an overlap
           separates gently, below top speed). -->
      <default class="collision">
        <geom type="ellipsoid" group="3" contype="1" conaffinity="1" density="0" condim="1"
              solref="-40 -20" solimp="0.9 0.95 0.01" margin="0.005"
              rgba="0.6 0.6 0.6 0.3"/>
      </default>
      <default class="fluid">
        <!-- the only geom the fluid model sees; its size is the calibrated fluid ellipsoid -->
        <geom type="ellipsoid" group="5" contype="0" conaffinity="0" density="0"
              fluidshape="ellipsoid" rgba="0.2 0.6 1 0.2"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="skin" rgba="0.95 0.45 0.10 1" specular="0.4" shininess="0.5"/>
    <material name="fin" rgba="0.75 0.30 0.05 1" specular="0.2"/>
    <material name="eye" rgba="0.05 0.05 0.05 1" specular="0.9" shininess="0.9"/>
  </asset>

  <worldbody>
    <body name="fish" pos="0 0 0.3" childclass="fish">
      <camera name="track" mode="trackcom" pos="-2.2 -2.2 2.4" xyaxes="0.707 -0.707 0 0.44 0.44 0.78"/>
      <!-- roll/pitch inertia only keeps the tensor physical: the joints are planar -->
      <inertial pos="0 0 0" mass="9.9" diaginertia="1.6 1.6 3.029"/>
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="yaw" type="hinge" axis="0 0 1"/>
      <site name="center" pos="0 0 0"/>

      <geom name="hull" class="visual" type="ellipsoid" size="0.30 0.07 0.1125"/>
      <!-- the hull's horizontal section (0.30 x 0.07 m), made tall (0.30 m) so that the smallest
           separating direction of two overlapping fish is always in the plane -->
      <geom name="collision" class="collision" size="0.30 0.07 0.30"/>
      <geom name="fluid" class="fluid" size="0.30 0.07 0.1125"/>

      <geom name="eye_left" class="visual" type="sphere" pos="0.20 0.052 0.035" size="0.014" material="eye"/>
      <geom name="eye_right" class="visual" type="sphere" pos="0.20 -0.052 0.035" size="0.014" material="eye"/>
      <geom name="dorsal_fin" class="fin" pos="-0.02 0 0.115" euler="0 -20 0" size="0.09 0.005 0.05"/>
      <geom name="pectoral_left" class="fin" pos="0.10 0.085 -0.04" euler="10 0 30" size="0.06 0.035 0.004"/>
      <geom name="pectoral_right" class="fin" pos="0.10 -0.085 -0.04" euler="-10 0 -30" size="0.06 0.035 0.004"/>
      <geom name="peduncle" class="visual" type="capsule" fromto="-0.26 0 0 -0.36 0 0" size="0.025"/>

      <!-- Caudal fin. Welded (massless) by default; fishmj.mjcf adds a hinge, 0.3 kg and a
           position servo when the flapping-tail knob is on. -->
      <body name="tail" pos="-0.36 0 0">
        <geom name="caudal_upper" class="fin" pos="-0.06 0 0.045" euler="0 -40 0" size="0.08 0.005 0.022"/>
        <geom name="caudal_lower" class="fin" pos="-0.06 0 -0.045" euler="0 40 0" size="0.08 0.005 0.022"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- tau_u along body x and tau_r about body z, applied at the centre of mass; ranges of
         Sec. 3.1.2 (a follower's 0-8 N, +-6 N m; the leader uses 0-6 N of it) -->
    <motor name="thrust" site="center" gear="1 0 0 0 0 0" ctrllimited="true" ctrlrange="0 8"/>
    <motor name="yaw_moment" site="center" gear="0 0 0 0 0 1" ctrllimited="true"
           ctrlrange="-6 6"/>
  </actuator>
</mujoco>
