<!-- simplan arena: filled in by simplan.sim.build_mjcf with string.Template fields. -->
<mujoco model="${name}">
  <compiler angle="radian" autolimits="true"/>
  <!-- Only the slide joints move, so gravity does no work; robots never touch the floor. -->
  <option timestep="${timestep}"/>
  <size memory="${memory}"/>
  <visual>
    <global offwidth="${offwidth}" offheight="${offheight}"/>
    <!-- Software GL (llvmpipe) cost per 640x480 frame, measured: 4x MSAA 2.5x, a floor texture
         +40 %, 28-slice cylinders +30 %. So: no MSAA, a plain floor, 16 slices. -->
    <quality shadowsize="2048" offsamples="0" numslices="16" numstacks="4"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.25 0.25 0.25" specular="0.05 0.05 0.05"/>
    <map znear="0.01" zfar="${zfar}"/>
  </visual>
  <asset>
    <material name="floor" rgba="0.80 0.80 0.78 1" reflectance="0" specular="0"/>
    <material name="obstacle" rgba="0.35 0.36 0.40 1"/>
  </asset>
  <default>
    <!-- Robot collision geoms: spheres centred at z = radius, so every contact is the exact 2D
         disc-disc / disc-obstacle geometry (analytic collision, no convex solver). -->
    <default class="robot">
      <geom type="sphere" contype="1" conaffinity="1" condim="3" friction="0.3 0.005 0.0001"
            solref="0.01 1" group="3"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" group="0" mass="0"/>
    </default>
    <default class="obstacle">
      <geom contype="1" conaffinity="1" condim="3" friction="0.3 0.005 0.0001" solref="0.01 1"
            material="obstacle"/>
    </default>
  </default>
  <worldbody>
    <light name="sun" directional="true" pos="${center_x} ${center_y} ${light_z}" dir="0.2 0.3 -1"
           diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1" castshadow="true"/>
    <camera name="top" mode="fixed" pos="${center_x} ${center_y} ${camera_z}" xyaxes="1 0 0 0 1 0"
            fovy="${fovy}"/>
${floor}
${obstacles}
${goals}
${robots}
  </worldbody>
  <actuator>
${actuators}
  </actuator>
</mujoco>
