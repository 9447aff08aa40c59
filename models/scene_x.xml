<mujoco model="mecanum scene">
  <include file="mecanum_x.xml"/>

  <statistic center="0 0 0.1" extent="1.2"/>

  <visual>
    <headlight diffuse="0.3 0.3 0.3" ambient="0.25 0.25 0.25" specular="0 0 0"/>
    <global azimuth="120" elevation="-25"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
      rgb1="0.82 0.82 0.78" rgb2="0.55 0.57 0.6"/>
    <material name="grid" texture="grid" texrepeat="2 2" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key" pos="1 -1 3" dir="-0.3 0.3 -1" diffuse="0.7 0.7 0.7" specular="0.1 0.1 0.1"/>
    <light name="fill" pos="-2 2 4" dir="0.4 -0.4 -1" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
    <!-- an ordinary floor: MuJoCo's default bits and friction; its contact applies to user
         bodies (priority above their default 0), the rollers carry their own
         (priority 2) -->
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" priority="1"
      solref="0.005 1"/>
    <camera name="overview" pos="0 -4 3" xyaxes="1 0 0 0 0.6 0.8"/>
  </worldbody>
</mujoco>
