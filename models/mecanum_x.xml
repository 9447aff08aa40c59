<mujoco model="mecanum">
  <compiler angle="radian" autolimits="true" meshdir="assets"/>

  <option timestep="0.00025" impratio="100" tolerance="1e-10" cone="elliptic" jacobian="sparse" iterations="50">
    <flag midphase="disable" island="disable"/>
  </option>

  <size nkey="1"/>

  <default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="2" density="0"/>
    </default>
    <default class="collision">
      <geom contype="2" group="3" priority="2" friction="1 0 0" solref="-2550 -10" solimp="0.5 0.99 0.0003" rgba="0.8 0.3 0.2 0.5"/>
    </default>
  </default>

  <asset>
    <material name="chassis" rgba="0.25 0.27 0.3 1"/>
    <material name="hub" rgba="0.65 0.66 0.68 1"/>
    <material name="roller" rgba="0.12 0.12 0.12 1"/>
    <mesh name="roller" content_type="model/stl" file="roller.stl"/>
    <mesh name="hub" content_type="model/stl" file="hub.stl"/>
  </asset>

  <worldbody>
    <body name="chassis" pos="0 0 0.065995">
      <inertial pos="0 0 0" mass="9.072" diaginertia="1.66289 0.7552 2.36"/>
      <joint name="root" type="free"/>
      <geom name="chassis_box" class="visual" size="0.2 0.3 0.04" type="box" material="chassis"/>
      <site name="chassis_centre" size="0.01" group="4"/>
      <site name="chassis_com" size="0.012" group="4"/>
      <camera name="track" quat="0.88622 0.463265 0 0" pos="0 -1.6 1.1" mode="trackcom"/>
      <body name="front_right_wheel" pos="0.237 0.25 0">
        <inertial pos="0 0 0" mass="0.41" diaginertia="0.000670291 0.000335179 0.000335179"/>
        <joint name="front_right_spin" armature="3.12747e-05" axis="1 0 0"/>
        <geom name="front_right_hub" class="visual" type="mesh" material="hub" mesh="hub"/>
        <body name="front_right_roller_00" pos="0 0 -0.05602" quat="-0.270598 0.653281 0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_00_spin"/>
          <geom name="front_right_roller_00_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_00_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_01" pos="0 0.02801 -0.0485147" quat="-0.430459 0.560986 0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_01_spin"/>
          <geom name="front_right_roller_01_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_01_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_02" pos="0 0.0485147 -0.02801" quat="0.560986 -0.430459 0.092296 -0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_02_spin"/>
          <geom name="front_right_roller_02_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_02_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_03" pos="0 0.05602 0" quat="0.653281 -0.270598 0.270598 -0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_03_spin"/>
          <geom name="front_right_roller_03_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_03_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_04" pos="0 0.0485147 0.02801" quat="0.701057 -0.092296 0.430459 -0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_04_spin"/>
          <geom name="front_right_roller_04_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_04_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_05" pos="0 0.02801 0.0485147" quat="0.701057 0.092296 0.560986 -0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_05_spin"/>
          <geom name="front_right_roller_05_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_05_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_06" pos="0 0 0.05602" quat="0.653281 0.270598 0.653281 -0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_06_spin"/>
          <geom name="front_right_roller_06_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_06_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_07" pos="0 -0.02801 0.0485147" quat="0.560986 0.430459 0.701057 -0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_07_spin"/>
          <geom name="front_right_roller_07_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_07_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_08" pos="0 -0.0485147 0.02801" quat="0.430459 0.560986 0.701057 0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_08_spin"/>
          <geom name="front_right_roller_08_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_08_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_09" pos="0 -0.05602 0" quat="0.270598 0.653281 0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_09_spin"/>
          <geom name="front_right_roller_09_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_09_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_10" pos="0 -0.0485147 -0.02801" quat="0.092296 0.701057 0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_10_spin"/>
          <geom name="front_right_roller_10_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_10_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_right_roller_11" pos="0 -0.02801 -0.0485147" quat="-0.092296 0.701057 0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_right_roller_11_spin"/>
          <geom name="front_right_roller_11_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_right_roller_11_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
      </body>
      <body name="front_left_wheel" pos="-0.237 0.25 0" quat="0 0 0 1">
        <inertial pos="0 0 0" mass="0.41" diaginertia="0.000670291 0.000335179 0.000335179"/>
        <joint name="front_left_spin" armature="3.12747e-05" axis="1 0 0"/>
        <geom name="front_left_hub" class="visual" type="mesh" material="hub" mesh="hub"/>
        <body name="front_left_roller_00" pos="0 0 -0.05602" quat="0.270598 0.653281 -0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_00_spin"/>
          <geom name="front_left_roller_00_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_00_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_01" pos="0 0.02801 -0.0485147" quat="0.092296 0.701057 -0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_01_spin"/>
          <geom name="front_left_roller_01_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_01_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_02" pos="0 0.0485147 -0.02801" quat="-0.092296 0.701057 -0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_02_spin"/>
          <geom name="front_left_roller_02_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_02_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_03" pos="0 0.05602 0" quat="-0.270598 0.653281 -0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_03_spin"/>
          <geom name="front_left_roller_03_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_03_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_04" pos="0 0.0485147 0.02801" quat="0.430459 -0.560986 0.701057 -0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_04_spin"/>
          <geom name="front_left_roller_04_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_04_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_05" pos="0 0.02801 0.0485147" quat="0.560986 -0.430459 0.701057 0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_05_spin"/>
          <geom name="front_left_roller_05_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_05_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_06" pos="0 0 0.05602" quat="0.653281 -0.270598 0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_06_spin"/>
          <geom name="front_left_roller_06_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_06_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_07" pos="0 -0.02801 0.0485147" quat="0.701057 -0.092296 0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_07_spin"/>
          <geom name="front_left_roller_07_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_07_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_08" pos="0 -0.0485147 0.02801" quat="0.701057 0.092296 0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_08_spin"/>
          <geom name="front_left_roller_08_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_08_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_09" pos="0 -0.05602 0" quat="0.653281 0.270598 0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_09_spin"/>
          <geom name="front_left_roller_09_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_09_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_10" pos="0 -0.0485147 -0.02801" quat="0.560986 0.430459 0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_10_spin"/>
          <geom name="front_left_roller_10_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_10_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="front_left_roller_11" pos="0 -0.02801 -0.0485147" quat="0.430459 0.560986 -0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="front_left_roller_11_spin"/>
          <geom name="front_left_roller_11_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="front_left_roller_11_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
      </body>
      <body name="rear_left_wheel" pos="-0.237 -0.25 0" quat="0 0 0 1">
        <inertial pos="0 0 0" mass="0.41" diaginertia="0.000670291 0.000335179 0.000335179"/>
        <joint name="rear_left_spin" armature="3.12747e-05" axis="1 0 0"/>
        <geom name="rear_left_hub" class="visual" type="mesh" material="hub" mesh="hub"/>
        <body name="rear_left_roller_00" pos="0 0 -0.05602" quat="-0.270598 0.653281 0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_00_spin"/>
          <geom name="rear_left_roller_00_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_00_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_01" pos="0 0.02801 -0.0485147" quat="-0.430459 0.560986 0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_01_spin"/>
          <geom name="rear_left_roller_01_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_01_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_02" pos="0 0.0485147 -0.02801" quat="0.560986 -0.430459 0.092296 -0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_02_spin"/>
          <geom name="rear_left_roller_02_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_02_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_03" pos="0 0.05602 0" quat="0.653281 -0.270598 0.270598 -0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_03_spin"/>
          <geom name="rear_left_roller_03_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_03_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_04" pos="0 0.0485147 0.02801" quat="0.701057 -0.092296 0.430459 -0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_04_spin"/>
          <geom name="rear_left_roller_04_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_04_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_05" pos="0 0.02801 0.0485147" quat="0.701057 0.092296 0.560986 -0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_05_spin"/>
          <geom name="rear_left_roller_05_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_05_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_06" pos="0 0 0.05602" quat="0.653281 0.270598 0.653281 -0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_06_spin"/>
          <geom name="rear_left_roller_06_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_06_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_07" pos="0 -0.02801 0.0485147" quat="0.560986 0.430459 0.701057 -0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_07_spin"/>
          <geom name="rear_left_roller_07_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_07_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_08" pos="0 -0.0485147 0.02801" quat="0.430459 0.560986 0.701057 0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_08_spin"/>
          <geom name="rear_left_roller_08_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_08_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_09" pos="0 -0.05602 0" quat="0.270598 0.653281 0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_09_spin"/>
          <geom name="rear_left_roller_09_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_09_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_10" pos="0 -0.0485147 -0.02801" quat="0.092296 0.701057 0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_10_spin"/>
          <geom name="rear_left_roller_10_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_10_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_left_roller_11" pos="0 -0.02801 -0.0485147" quat="-0.092296 0.701057 0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_left_roller_11_spin"/>
          <geom name="rear_left_roller_11_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_left_roller_11_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
      </body>
      <body name="rear_right_wheel" pos="0.237 -0.25 0">
        <inertial pos="0 0 0" mass="0.41" diaginertia="0.000670291 0.000335179 0.000335179"/>
        <joint name="rear_right_spin" armature="3.12747e-05" axis="1 0 0"/>
        <geom name="rear_right_hub" class="visual" type="mesh" material="hub" mesh="hub"/>
        <body name="rear_right_roller_00" pos="0 0 -0.05602" quat="0.270598 0.653281 -0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_00_spin"/>
          <geom name="rear_right_roller_00_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_00_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_01" pos="0 0.02801 -0.0485147" quat="0.092296 0.701057 -0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_01_spin"/>
          <geom name="rear_right_roller_01_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_01_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_02" pos="0 0.0485147 -0.02801" quat="-0.092296 0.701057 -0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_02_spin"/>
          <geom name="rear_right_roller_02_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_02_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_03" pos="0 0.05602 0" quat="-0.270598 0.653281 -0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_03_spin"/>
          <geom name="rear_right_roller_03_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_03_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_04" pos="0 0.0485147 0.02801" quat="0.430459 -0.560986 0.701057 -0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_04_spin"/>
          <geom name="rear_right_roller_04_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_04_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_05" pos="0 0.02801 0.0485147" quat="0.560986 -0.430459 0.701057 0.092296">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_05_spin"/>
          <geom name="rear_right_roller_05_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_05_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_06" pos="0 0 0.05602" quat="0.653281 -0.270598 0.653281 0.270598">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_06_spin"/>
          <geom name="rear_right_roller_06_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_06_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_07" pos="0 -0.02801 0.0485147" quat="0.701057 -0.092296 0.560986 0.430459">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_07_spin"/>
          <geom name="rear_right_roller_07_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_07_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_08" pos="0 -0.0485147 0.02801" quat="0.701057 0.092296 0.430459 0.560986">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_08_spin"/>
          <geom name="rear_right_roller_08_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_08_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_09" pos="0 -0.05602 0" quat="0.653281 0.270598 0.270598 0.653281">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_09_spin"/>
          <geom name="rear_right_roller_09_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_09_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_10" pos="0 -0.0485147 -0.02801" quat="0.560986 0.430459 0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_10_spin"/>
          <geom name="rear_right_roller_10_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_10_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
        <body name="rear_right_roller_11" pos="0 -0.02801 -0.0485147" quat="0.430459 0.560986 -0.092296 0.701057">
          <inertial pos="0 0 0" mass="0.015" diaginertia="2.60064e-06 2.60064e-06 6.57881e-07"/>
          <joint name="rear_right_roller_11_spin"/>
          <geom name="rear_right_roller_11_visual" class="visual" type="mesh" material="roller" mesh="roller"/>
          <geom name="rear_right_roller_11_collision" class="collision" size="0.00997504 0.00997504 0.0366778" type="ellipsoid"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="front_right_motor" joint="front_right_spin" ctrlrange="-20 20" forcelimited="false"/>
    <general name="front_left_motor" joint="front_left_spin" ctrlrange="-20 20" forcelimited="false"/>
    <general name="rear_left_motor" joint="rear_left_spin" ctrlrange="-20 20" forcelimited="false"/>
    <general name="rear_right_motor" joint="rear_right_spin" ctrlrange="-20 20" forcelimited="false"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0.065995037708681745 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
