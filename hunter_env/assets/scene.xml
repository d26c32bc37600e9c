<!-- HUNTER on a flat floor, for a quick look: python -m mujoco.viewer --mjcf hunter_env/assets/scene.xml -->
<mujoco model="hunter scene">
  <include file="hunter.xml"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="0.1 0.15 0.2" width="64" height="64"/>
    <texture type="2d" name="grid" builtin="checker" rgb1="0.35 0.4 0.45" rgb2="0.25 0.3 0.35" width="256" height="256"/>
    <material name="ground" texture="grid" texrepeat="8 8" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light pos="0 0 6" dir="0 0.2 -1" directional="true"/>
    <!-- same contact parameters as the feet (model card, "Ground contact") -->
    <geom name="floor" type="plane" size="0 0 0.05" material="ground" contype="0" conaffinity="1"
          condim="3" friction="0.6 0.005 0.0001" solref="0.012555875118843767 1" solimp="0.99 0.99 0.001 0.5 2"/>
  </worldbody>
</mujoco>
