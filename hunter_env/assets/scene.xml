<!-- HUNTER on a flat floor, for a quick look: python -m mujoco.viewer --mjcf hunter_env/assets/scene.xml
     The scene's look (sky, light, the ground's material, the offscreen frame) is also the envs':
     hunter_env/world/model.py builds every course from this file, its floor replaced by the course. -->
<mujoco model="hunter scene">
  <include file="hunter.xml"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20" offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture type="skybox" name="sky" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="0.1 0.15 0.2" width="64" height="64"/>
    <texture type="2d" name="grid" builtin="checker" rgb1="0.35 0.4 0.45" rgb2="0.25 0.3 0.35" width="256" height="256"/>
    <material name="ground" texture="grid" texrepeat="2 2" texuniform="true" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0 0 6" dir="0 0.2 -1" directional="true" diffuse="0.6 0.6 0.6"/>
    <!-- the robot's collision class: the feet's contact parameters
         (hunter_env/assets/README.md "Ground contact: the paper's values in MuJoCo"),
         visible (group 0), colliding with the robot -->
    <geom name="floor" class="collision" type="plane" size="0 0 0.05" material="ground" group="0"
          contype="0" conaffinity="1"/>
  </worldbody>
</mujoco>
