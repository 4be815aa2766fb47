<!-- Packing-cell arena: global options, floor, lights, overview camera. -->
<mujoco model="packing_cell">
  <compiler angle="radian" autolimits="true" boundmass="1e-5" boundinertia="1e-11"/>
  <!-- implicitfast: stable with the stiff position servos at 2 ms; island sleep (MuJoCo 4)
       freezes boxes at rest so a full bin costs little. Elliptic cones with impratio 10:
       with pyramidal cones a sealed box creeps across the cups (0.7 mm/s under its own
       weight in a side grasp, measured by the motion layer) from soft-contact
       regularization; elliptic + impratio 10 cuts that to 0.03 mm/s. -->
  <option timestep="0.002" integrator="implicitfast" sleep_tolerance="0.001" cone="elliptic"
          impratio="10">
    <flag sleep="enable"/>
  </option>
  <size memory="64M"/>
  <visual>
    <map znear="0.01"/>
    <quality shadowsize="4096"/>
    <headlight diffuse="0.5 0.5 0.5" ambient="0.35 0.35 0.35" specular="0 0 0"/>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.15 0.15 0.2" width="512" height="3072"/>
    <texture type="2d" name="floor" builtin="checker" mark="edge" rgb1="0.42 0.43 0.45"
             rgb2="0.38 0.39 0.41" markrgb="0.6 0.6 0.6" width="300" height="300"/>
    <material name="floor" texture="floor" texuniform="true" texrepeat="4 4" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light pos="0.3 0 4" dir="0 0 -1" directional="true" castshadow="true" diffuse="0.6 0.6 0.6"/>
    <light pos="-2 -2 3" dir="1 1 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="6 6 0.1" material="floor"/>
    <camera name="overview" pos="2.6 -2.6 2.6" xyaxes="0.7071 0.7071 0 -0.4 0.4 0.825" fovy="50"/>
  </worldbody>
</mujoco>
