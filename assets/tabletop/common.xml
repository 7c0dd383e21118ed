<!-- Settings shared by every tabletop scene: compiler, physics options, rendering, defaults, materials.
     Rendering quality (offscreen size, shadow map, MSAA) is overwritten at load time from sim.* config. -->
<mujocoinclude>
  <compiler angle="radian" coordinate="local" inertiafromgeom="auto"/>
  <!-- timestep is replaced by 0.05 s / sim.substeps (default 16) when the model is loaded -->
  <option timestep="0.003125" gravity="0 0 -9.81" cone="elliptic" impratio="10" solver="Newton"
          iterations="30" tolerance="1e-8"/>
  <!-- Constraint, contact and stack sizes: MuJoCo 2.2 preallocates all three per mjData, and its
       automatic nstack grows with njmax squared (njmax 3000 gave 46M mjtNum, 370 MB per mjData; 20
       evaluation environments held 5 GB). The scripted experts peak at about 45 contacts, 120
       constraint rows and 25K mjtNum of stack (tests/sim/expert_test.cc checks the headroom). -->
  <size njmax="1000" nconmax="300" nstack="1000000"/>
  <visual>
    <global offwidth="128" offheight="128" fovy="45"/>
    <quality shadowsize="1024" offsamples="0" numslices="16" numstacks="8" numquads="1"/>
    <map znear="0.002" zfar="30"/>
    <!-- ambient + headlight + sun stay below 1 so colours never saturate (close-up wrist views) -->
    <headlight ambient="0.3 0.3 0.3" diffuse="0.3 0.3 0.3" specular="0.03 0.03 0.03"/>
  </visual>
  <default>
    <geom type="box" friction="1 0.005 0.0001" solref="0.01 1" condim="3"/>
    <!-- Contact bits: static furniture (1/1) and moving furniture parts (drawers, the knob: 2/0)
         never test each other; objects and the gripper (1/3) touch both. -->
    <!-- static furniture: collides, rendered -->
    <default class="fixture">
      <geom group="0" contype="1" conaffinity="1" density="500"/>
    </default>
    <!-- moving furniture parts (drawers, knobs): touch objects and the gripper only -->
    <default class="moving_fixture">
      <geom group="0" contype="2" conaffinity="0" density="500"/>
    </default>
    <!-- drawn only: no contacts, no mass -->
    <default class="visual">
      <geom group="1" contype="0" conaffinity="0" density="0"/>
    </default>
    <!-- collision only (not drawn): used where the drawn shape is a cylinder, so resting
         contacts are box-box (several contact points, stable standing) -->
    <default class="collision">
      <geom group="3" contype="1" conaffinity="3" density="500" rgba="0.5 0.5 0.5 1"/>
    </default>
    <!-- movable objects drawn and colliding with the same box -->
    <default class="object">
      <geom group="0" contype="1" conaffinity="3" density="500"/>
    </default>
    <default class="finger">
      <geom group="0" contype="1" conaffinity="3" density="1000" condim="4"
            friction="1.5 0.02 0.0002" rgba="0.78 0.78 0.8 1"/>
    </default>
    <default class="region">
      <site type="box" group="4" rgba="0 1 0 0.3"/>
    </default>
  </default>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.34 0.36 0.4" rgb2="0.28 0.3 0.33"
             width="128" height="128"/>
    <material name="floor" texture="floor" texrepeat="8 8" specular="0" shininess="0"/>
    <material name="wall" rgba="0.78 0.8 0.82 1" specular="0"/>
    <material name="table" rgba="0.66 0.55 0.42 1" specular="0.05"/>
    <material name="wood" rgba="0.5 0.33 0.2 1" specular="0.1"/>
    <material name="wood_light" rgba="0.68 0.5 0.32 1" specular="0.1"/>
    <material name="metal" rgba="0.82 0.82 0.85 1" specular="0.4" shininess="0.5"/>
    <material name="gripper" rgba="0.22 0.23 0.26 1" specular="0.3"/>
  </asset>
</mujocoinclude>
