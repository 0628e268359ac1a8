<!--
  fishmj pool: the paper's 8 m x 8 m workspace, x and y in [0, 8] m, water 0.6 m deep (fish swim at
  z = 0.3 m and never leave that plane). Floor plus low walls (0.4 m) just outside [0, 8]^2; walls
  are not collidable unless fishmj.mjcf is asked for solid walls (the paper's model has none).
  Lights cast no shadows. Cameras: `top` looks straight down on the whole pool; `track` follows
  fish 0 and comes with the fish (models/fish.xml), since a camera follows the body it sits on.
  This file is the empty pool: fishmj.mjcf.build_model attaches N fish to it, and scene.xml
  includes it with one fish.
-->
<mujoco model="fishmj_pool">
  <compiler angle="degree"/>
  <option timestep="0.01" density="1000" viscosity="0" integrator="implicitfast"/>

  <visual>
    <global offwidth="1280" offheight="960" azimuth="-90" elevation="-60"/>
    <!-- no shadows, no multisampling: 2-3x faster off-screen rendering on a CPU (llvmpipe) -->
    <quality shadowsize="0" offsamples="0"/>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.35 0.35 0.35" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
  </visual>

  <default>
    <default class="pool">
      <geom contype="0" conaffinity="0" group="0" density="0"/>
      <default class="wall">
        <geom type="box" material="wall"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="tiles" type="2d" builtin="checker" rgb1="0.55 0.75 0.85" rgb2="0.45 0.65 0.78"
             width="512" height="512" mark="edge" markrgb="0.3 0.45 0.55"/>
    <material name="floor" texture="tiles" texrepeat="8 8" reflectance="0"/>
    <material name="wall" rgba="0.85 0.88 0.9 1"/>
    <material name="marker" rgba="0.1 0.8 0.2 0.9"/>
  </asset>

  <worldbody>
    <light name="sun" directional="true" castshadow="false" pos="4 4 12" dir="0 0 -1"
           diffuse="0.6 0.6 0.6"/>
    <light name="fill" directional="true" castshadow="false" pos="0 0 8" dir="0.5 0.5 -1"
           diffuse="0.25 0.25 0.25"/>
    <camera name="top" pos="4 4 10.6" xyaxes="1 0 0 0 1 0" fovy="45"/>
    <geom name="floor" class="pool" type="plane" pos="4 4 0" size="4 4 0.05" material="floor"/>
    <geom name="wall_south" class="wall" pos="4 -0.05 0.2" size="4.1 0.05 0.2"/>
    <geom name="wall_north" class="wall" pos="4 8.05 0.2" size="4.1 0.05 0.2"/>
    <geom name="wall_west" class="wall" pos="-0.05 4 0.2" size="0.05 4 0.2"/>
    <geom name="wall_east" class="wall" pos="8.05 4 0.2" size="0.05 4 0.2"/>
  </worldbody>
</mujoco>
