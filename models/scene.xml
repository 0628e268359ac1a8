<!--
  One fish in the pool, Menagerie style: the robot (fish.xml) included in its environment
  (pool.xml). `python -m mujoco.viewer --mjcf=models/scene.xml` shows it. This is the twin's fish
  in the pool's default medium; fishmj's plants build their schools with fishmj.mjcf.build_model
  (N fish attached with prefixes, the calibrated fluid or the twin's virtual masses).
-->
<mujoco model="fishmj_scene">
  <include file="pool.xml"/>
  <include file="fish.xml"/>
</mujoco>
