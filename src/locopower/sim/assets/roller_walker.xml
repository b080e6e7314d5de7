<!--
  Roller-Walker: a sprawling quadruped (TITAN-VIII-like) with a passive wheel at each foot.
  The values of the built-in robot file roller_walker.yaml beside this file (documented there and
  in README.md). Elements are looked up by name; model.py patches every value of a robot file
  through mujoco.MjSpec, so this file and the built-in robot must agree (tested).
  Units: SI, angles in radians. Leg names: F/H = front/hind, L/R = left/right.
-->
<mujoco model="roller_walker">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast" cone="elliptic" gravity="0 0 -9.80665"/>
  <default>
    <joint damping="0" armature="0"/>
    <geom contype="0" conaffinity="0" condim="3" rgba="0.6 0.6 0.65 1"/>
    <default class="yaw"><joint type="hinge" axis="0 0 1" armature="1.0132883323605912"/></default>
    <default class="hip"><joint type="hinge" axis="0 -1 0" armature="1.5714051211014812"/></default>
    <default class="knee"><joint type="hinge" axis="0 -1 0" armature="0.6405746831185652"/></default>
    <default class="ankle"><joint type="hinge" axis="0 -1 0" armature="0.001"/></default>
    <default class="wheel"><joint type="hinge" axis="1 0 0"/></default>
    <default class="link"><geom type="capsule" size="0.02"/></default>
    <default class="fork"><geom type="box" size="0.015 0.03 0.03" pos="0 0 0.03"/></default>
    <default class="wheel_inertia"><geom type="cylinder" size="0.0425 0.012" euler="0 1.5707963267948966 0" rgba="0.1 0.1 0.1 1"/></default>
    <default class="tyre">
      <geom type="sphere" size="0.0425" mass="0" contype="1" conaffinity="0" friction="0.417 0 0"
            solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.1 0.1 0.1 0"/>
    </default>
    <default class="pos_servo">
      <general dyntype="integrator" gaintype="fixed" biastype="affine" gainprm="3000" biasprm="0 -3000 0"/>
    </default>
    <default class="vel_servo">
      <general dyntype="integrator" gaintype="fixed" biastype="affine" gainprm="100" biasprm="0 0 -100"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.05" contype="0" conaffinity="1" friction="0.417 0 0"
          solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.8 0.8 0.75 1"/>
    <body name="torso" pos="0 0 0.2025">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.3 0.15 0.05" mass="25.6" contype="1" rgba="0.3 0.4 0.7 1"/>
      <site name="imu"/>
      <!-- leg FL: coxa frame x = outward along the axle, z = up -->
      <body name="coxa_FL" pos="0.25 0.15 0" euler="0 0 1.5707963267948966">
        <joint name="yaw_FL" class="yaw"/>
        <geom name="coxa_FL" class="link" fromto="0 0 0 0.06 0 0" mass="0.8"/>
        <body name="thigh_FL" pos="0.06 0 0">
          <joint name="hip_FL" class="hip"/>
          <geom name="thigh_FL" class="link" fromto="0 0 0 0.22 0 0" mass="1.0"/>
          <body name="shank_FL" pos="0.22 0 0">
            <joint name="knee_FL" class="knee"/>
            <geom name="shank_FL" class="link" fromto="0 0 0 0.22 0 0" mass="0.6"/>
            <body name="ankle_FL" pos="0.22 0 0">
              <joint name="ankle_FL" class="ankle"/>
              <geom name="ankle_FL" class="fork" mass="0.3"/>
              <body name="wheel_FL">
                <joint name="wheel_FL" class="wheel"/>
                <geom name="wheel_FL" class="wheel_inertia" mass="0.3"/>
                <geom name="tyre_FL" class="tyre"/>
                <site name="hub_FL"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- leg FR: coxa frame x = outward along the axle, z = up -->
      <body name="coxa_FR" pos="0.25 -0.15 0" euler="0 0 -1.5707963267948966">
        <joint name="yaw_FR" class="yaw"/>
        <geom name="coxa_FR" class="link" fromto="0 0 0 0.06 0 0" mass="0.8"/>
        <body name="thigh_FR" pos="0.06 0 0">
          <joint name="hip_FR" class="hip"/>
          <geom name="thigh_FR" class="link" fromto="0 0 0 0.22 0 0" mass="1.0"/>
          <body name="shank_FR" pos="0.22 0 0">
            <joint name="knee_FR" class="knee"/>
            <geom name="shank_FR" class="link" fromto="0 0 0 0.22 0 0" mass="0.6"/>
            <body name="ankle_FR" pos="0.22 0 0">
              <joint name="ankle_FR" class="ankle"/>
              <geom name="ankle_FR" class="fork" mass="0.3"/>
              <body name="wheel_FR">
                <joint name="wheel_FR" class="wheel"/>
                <geom name="wheel_FR" class="wheel_inertia" mass="0.3"/>
                <geom name="tyre_FR" class="tyre"/>
                <site name="hub_FR"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- leg HL: coxa frame x = outward along the axle, z = up -->
      <body name="coxa_HL" pos="-0.25 0.15 0" euler="0 0 1.5707963267948966">
        <joint name="yaw_HL" class="yaw"/>
        <geom name="coxa_HL" class="link" fromto="0 0 0 0.06 0 0" mass="0.8"/>
        <body name="thigh_HL" pos="0.06 0 0">
          <joint name="hip_HL" class="hip"/>
          <geom name="thigh_HL" class="link" fromto="0 0 0 0.22 0 0" mass="1.0"/>
          <body name="shank_HL" pos="0.22 0 0">
            <joint name="knee_HL" class="knee"/>
            <geom name="shank_HL" class="link" fromto="0 0 0 0.22 0 0" mass="0.6"/>
            <body name="ankle_HL" pos="0.22 0 0">
              <joint name="ankle_HL" class="ankle"/>
              <geom name="ankle_HL" class="fork" mass="0.3"/>
              <body name="wheel_HL">
                <joint name="wheel_HL" class="wheel"/>
                <geom name="wheel_HL" class="wheel_inertia" mass="0.3"/>
                <geom name="tyre_HL" class="tyre"/>
                <site name="hub_HL"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- leg HR: coxa frame x = outward along the axle, z = up -->
      <body name="coxa_HR" pos="-0.25 -0.15 0" euler="0 0 -1.5707963267948966">
        <joint name="yaw_HR" class="yaw"/>
        <geom name="coxa_HR" class="link" fromto="0 0 0 0.06 0 0" mass="0.8"/>
        <body name="thigh_HR" pos="0.06 0 0">
          <joint name="hip_HR" class="hip"/>
          <geom name="thigh_HR" class="link" fromto="0 0 0 0.22 0 0" mass="1.0"/>
          <body name="shank_HR" pos="0.22 0 0">
            <joint name="knee_HR" class="knee"/>
            <geom name="shank_HR" class="link" fromto="0 0 0 0.22 0 0" mass="0.6"/>
            <body name="ankle_HR" pos="0.22 0 0">
              <joint name="ankle_HR" class="ankle"/>
              <geom name="ankle_HR" class="fork" mass="0.3"/>
              <body name="wheel_HR">
                <joint name="wheel_HR" class="wheel"/>
                <geom name="wheel_HR" class="wheel_inertia" mass="0.3"/>
                <geom name="tyre_HR" class="tyre"/>
                <site name="hub_HR"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="level_FL"><joint joint="hip_FL" coef="1"/><joint joint="knee_FL" coef="1"/><joint joint="ankle_FL" coef="1"/></fixed>
    <fixed name="level_FR"><joint joint="hip_FR" coef="1"/><joint joint="knee_FR" coef="1"/><joint joint="ankle_FR" coef="1"/></fixed>
    <fixed name="level_HL"><joint joint="hip_HL" coef="1"/><joint joint="knee_HL" coef="1"/><joint joint="ankle_HL" coef="1"/></fixed>
    <fixed name="level_HR"><joint joint="hip_HR" coef="1"/><joint joint="knee_HR" coef="1"/><joint joint="ankle_HR" coef="1"/></fixed>
  </tendon>
  <equality>
    <tendon name="level_FL" tendon1="level_FL" polycoef="0 0 0 0 0" solref="0.004 1"/>
    <tendon name="level_FR" tendon1="level_FR" polycoef="0 0 0 0 0" solref="0.004 1"/>
    <tendon name="level_HL" tendon1="level_HL" polycoef="0 0 0 0 0" solref="0.004 1"/>
    <tendon name="level_HR" tendon1="level_HR" polycoef="0 0 0 0 0" solref="0.004 1"/>
    <!-- wheel locks (used as soles by the crawl gait): off while skating -->
    <joint name="lock_FL" joint1="wheel_FL" polycoef="0 0 0 0 0" active="false" solref="0.004 1"/>
    <joint name="lock_FR" joint1="wheel_FR" polycoef="0 0 0 0 0" active="false" solref="0.004 1"/>
    <joint name="lock_HL" joint1="wheel_HL" polycoef="0 0 0 0 0" active="false" solref="0.004 1"/>
    <joint name="lock_HR" joint1="wheel_HR" polycoef="0 0 0 0 0" active="false" solref="0.004 1"/>
  </equality>
  <actuator>
    <!-- joint servo: a position target and a rate target, each integrated from its control so
         both move continuously between control updates; the joint torque is the sum
         kp (q_ref - q) + kv (qd_ref - qd) (sensor tau_<joint>) -->
    <general name="pos_yaw_FL" joint="yaw_FL" class="pos_servo"/>
    <general name="pos_hip_FL" joint="hip_FL" class="pos_servo"/>
    <general name="pos_knee_FL" joint="knee_FL" class="pos_servo"/>
    <general name="pos_yaw_FR" joint="yaw_FR" class="pos_servo"/>
    <general name="pos_hip_FR" joint="hip_FR" class="pos_servo"/>
    <general name="pos_knee_FR" joint="knee_FR" class="pos_servo"/>
    <general name="pos_yaw_HL" joint="yaw_HL" class="pos_servo"/>
    <general name="pos_hip_HL" joint="hip_HL" class="pos_servo"/>
    <general name="pos_knee_HL" joint="knee_HL" class="pos_servo"/>
    <general name="pos_yaw_HR" joint="yaw_HR" class="pos_servo"/>
    <general name="pos_hip_HR" joint="hip_HR" class="pos_servo"/>
    <general name="pos_knee_HR" joint="knee_HR" class="pos_servo"/>
    <general name="vel_yaw_FL" joint="yaw_FL" class="vel_servo"/>
    <general name="vel_hip_FL" joint="hip_FL" class="vel_servo"/>
    <general name="vel_knee_FL" joint="knee_FL" class="vel_servo"/>
    <general name="vel_yaw_FR" joint="yaw_FR" class="vel_servo"/>
    <general name="vel_hip_FR" joint="hip_FR" class="vel_servo"/>
    <general name="vel_knee_FR" joint="knee_FR" class="vel_servo"/>
    <general name="vel_yaw_HL" joint="yaw_HL" class="vel_servo"/>
    <general name="vel_hip_HL" joint="hip_HL" class="vel_servo"/>
    <general name="vel_knee_HL" joint="knee_HL" class="vel_servo"/>
    <general name="vel_yaw_HR" joint="yaw_HR" class="vel_servo"/>
    <general name="vel_hip_HR" joint="hip_HR" class="vel_servo"/>
    <general name="vel_knee_HR" joint="knee_HR" class="vel_servo"/>
  </actuator>
  <sensor>
    <contact name="load_FL" geom1="floor" geom2="tyre_FL" data="force" reduce="netforce"/>
    <contact name="load_FR" geom1="floor" geom2="tyre_FR" data="force" reduce="netforce"/>
    <contact name="load_HL" geom1="floor" geom2="tyre_HL" data="force" reduce="netforce"/>
    <contact name="load_HR" geom1="floor" geom2="tyre_HR" data="force" reduce="netforce"/>
    <framelinvel name="hubvel_FL" objtype="site" objname="hub_FL"/>
    <framexaxis name="axle_FL" objtype="site" objname="hub_FL"/>
    <framelinvel name="hubvel_FR" objtype="site" objname="hub_FR"/>
    <framexaxis name="axle_FR" objtype="site" objname="hub_FR"/>
    <framelinvel name="hubvel_HL" objtype="site" objname="hub_HL"/>
    <framexaxis name="axle_HL" objtype="site" objname="hub_HL"/>
    <framelinvel name="hubvel_HR" objtype="site" objname="hub_HR"/>
    <framexaxis name="axle_HR" objtype="site" objname="hub_HR"/>
    <jointvel name="wheelvel_FL" joint="wheel_FL"/>
    <jointvel name="wheelvel_FR" joint="wheel_FR"/>
    <jointvel name="wheelvel_HL" joint="wheel_HL"/>
    <jointvel name="wheelvel_HR" joint="wheel_HR"/>
    <jointactuatorfrc name="tau_yaw_FL" joint="yaw_FL"/>
    <jointactuatorfrc name="tau_hip_FL" joint="hip_FL"/>
    <jointactuatorfrc name="tau_knee_FL" joint="knee_FL"/>
    <jointactuatorfrc name="tau_yaw_FR" joint="yaw_FR"/>
    <jointactuatorfrc name="tau_hip_FR" joint="hip_FR"/>
    <jointactuatorfrc name="tau_knee_FR" joint="knee_FR"/>
    <jointactuatorfrc name="tau_yaw_HL" joint="yaw_HL"/>
    <jointactuatorfrc name="tau_hip_HL" joint="hip_HL"/>
    <jointactuatorfrc name="tau_knee_HL" joint="knee_HL"/>
    <jointactuatorfrc name="tau_yaw_HR" joint="yaw_HR"/>
    <jointactuatorfrc name="tau_hip_HR" joint="hip_HR"/>
    <jointactuatorfrc name="tau_knee_HR" joint="knee_HR"/>
    <jointvel name="qd_yaw_FL" joint="yaw_FL"/>
    <jointvel name="qd_hip_FL" joint="hip_FL"/>
    <jointvel name="qd_knee_FL" joint="knee_FL"/>
    <jointvel name="qd_yaw_FR" joint="yaw_FR"/>
    <jointvel name="qd_hip_FR" joint="hip_FR"/>
    <jointvel name="qd_knee_FR" joint="knee_FR"/>
    <jointvel name="qd_yaw_HL" joint="yaw_HL"/>
    <jointvel name="qd_hip_HL" joint="hip_HL"/>
    <jointvel name="qd_knee_HL" joint="knee_HL"/>
    <jointvel name="qd_yaw_HR" joint="yaw_HR"/>
    <jointvel name="qd_hip_HR" joint="hip_HR"/>
    <jointvel name="qd_knee_HR" joint="knee_HR"/>
    <frameangvel name="hubangvel_FL" objtype="site" objname="hub_FL"/>
    <frameangvel name="hubangvel_FR" objtype="site" objname="hub_FR"/>
    <frameangvel name="hubangvel_HL" objtype="site" objname="hub_HL"/>
    <frameangvel name="hubangvel_HR" objtype="site" objname="hub_HR"/>
    <framepos name="hubpos_FL" objtype="site" objname="hub_FL"/>
    <framepos name="hubpos_FR" objtype="site" objname="hub_FR"/>
    <framepos name="hubpos_HL" objtype="site" objname="hub_HL"/>
    <framepos name="hubpos_HR" objtype="site" objname="hub_HR"/>
    <subtreecom name="com" body="torso"/>
    <tendonpos name="tilt_FL" tendon="level_FL"/>
    <tendonpos name="tilt_FR" tendon="level_FR"/>
    <tendonpos name="tilt_HL" tendon="level_HL"/>
    <tendonpos name="tilt_HR" tendon="level_HR"/>
  </sensor>
</mujoco>
