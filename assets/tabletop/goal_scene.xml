<!-- tabletop-goal: one shared layout for the 10 goal tasks (after LIBERO-Goal): a cabinet with three
     sliding drawers, a stove with a turning knob, a wine rack, and four objects (bowl, plate, cream
     cheese, wine bottle). Table top at z = 0.8; +x faces the agentview camera. Object bodies have
     their origin at the bottom centre. Sites of class "region" are predicate and placement regions
     (box half-sizes; not drawn). -->
<mujoco model="tabletop-goal">
  <include file="common.xml"/>
  <asset>
    <material name="bowl" rgba="0.13 0.13 0.15 1" specular="0.3"/>
    <material name="plate" rgba="0.93 0.93 0.9 1" specular="0.2"/>
    <material name="stove" rgba="0.2 0.2 0.22 1" specular="0.2"/>
    <material name="bottle" rgba="0.12 0.4 0.2 1" specular="0.5" shininess="0.6"/>
  </asset>
  <worldbody>
    <include file="arena.xml"/>

    <!-- the table: drawn as a box, colliding as a plane at its top (z = 0.8; cheap and robust
         against every box, and a plane in the world body gives no duplicate contacts) -->
    <body name="table" pos="0 0 0.4">
      <inertial pos="0 0 0" mass="40" diaginertia="4 4 4"/>
      <geom name="table" class="visual" size="0.5 0.6 0.4" material="table"/>
    </body>
    <geom name="table_top" class="fixture" type="plane" size="0.5 0.6 0.01" pos="0 0 0.8" group="3"/>
    <!-- placement regions of the initial states and the region in front of the stove: world sites
         5 mm below the table top with half-height 5 mm (their top face is the table top) -->
    <site name="bowl_init_region" class="region" pos="0.08 0.02 0.795" size="0.03 0.03 0.005"/>
    <site name="plate_init_region" class="region" pos="0.25 -0.17 0.795" size="0.02 0.02 0.005"/>
    <site name="cream_cheese_init_region" class="region" pos="0.24 0.15 0.795" size="0.025 0.025 0.005"/>
    <site name="wine_bottle_init_region" class="region" pos="-0.06 0.08 0.795" size="0.02 0.02 0.005"/>
    <site name="stove_front_region" class="region" pos="0.09 -0.25 0.795" size="0.05 0.06 0.005"/>

    <!-- cabinet: 0.24 deep, 0.30 wide, 0.33 tall; drawers slide out along +x (range 0..0.16 m).
         Handles are fins, staggered in y so the gripper can reach a lower one past an upper one. -->
    <body name="cabinet" pos="-0.30 0.30 0.8">
      <geom class="fixture" size="0.12 0.15 0.005" pos="0 0 0.005" material="wood"/>
      <geom name="cabinet_top" class="fixture" size="0.12 0.15 0.005" pos="0 0 0.325" material="wood"/>
      <geom class="fixture" size="0.12 0.005 0.16" pos="0 0.145 0.165" material="wood"/>
      <geom class="fixture" size="0.12 0.005 0.16" pos="0 -0.145 0.165" material="wood"/>
      <geom class="fixture" size="0.005 0.14 0.16" pos="-0.115 0 0.165" material="wood"/>
      <geom class="fixture" size="0.115 0.14 0.003" pos="0 0 0.113" material="wood"/>
      <geom class="fixture" size="0.115 0.14 0.003" pos="0 0 0.219" material="wood"/>
      <site name="cabinet_top_side" class="region" pos="0 0 0.325" size="0.10 0.12 0.005"/>
      <body name="cabinet_bottom_drawer" pos="0 0 0.012">
        <joint name="cabinet_bottom_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.16"
               damping="3" frictionloss="0.3" armature="0.05"/>
        <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
        <geom name="cabinet_bottom_drawer_handle" class="moving_fixture" size="0.025 0.006 0.015"
              pos="0.145 0.09 0.047" material="metal"/>
        <site name="cabinet_bottom_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
      </body>
      <body name="cabinet_middle_drawer" pos="0 0 0.118">
        <joint name="cabinet_middle_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.16"
               damping="3" frictionloss="0.3" armature="0.05"/>
        <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
        <geom name="cabinet_middle_drawer_handle" class="moving_fixture" size="0.025 0.006 0.015"
              pos="0.145 0 0.047" material="metal"/>
        <site name="cabinet_middle_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
      </body>
      <body name="cabinet_top_drawer" pos="0 0 0.224">
        <joint name="cabinet_top_drawer" type="slide" axis="1 0 0" limited="true" range="0 0.16"
               damping="3" frictionloss="0.3" armature="0.05"/>
        <geom class="moving_fixture" size="0.005 0.138 0.046" pos="0.115 0 0.047" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.128 0.004" pos="0.002 0 0.004" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.108 0.004 0.03" pos="0.002 -0.124 0.034" material="wood_light"/>
        <geom class="moving_fixture" size="0.004 0.12 0.03" pos="-0.106 0 0.034" material="wood_light"/>
        <geom name="cabinet_top_drawer_handle" class="moving_fixture" size="0.025 0.006 0.015"
              pos="0.145 -0.09 0.047" material="metal"/>
        <site name="cabinet_top_region" class="region" pos="0 0 0.038" size="0.10 0.12 0.03"/>
      </body>
    </body>

    <!-- stove: a flat base, one burner (turns red when on) and a knob on a vertical hinge -->
    <body name="stove" pos="-0.15 -0.25 0.8">
      <geom name="stove_base" class="fixture" size="0.12 0.12 0.015" pos="0 0 0.015" material="stove"/>
      <geom name="stove_burner" class="visual" type="cylinder" size="0.07 0.004" pos="-0.02 0 0.034"
            rgba="0.38 0.38 0.4 1"/>
      <geom class="collision" size="0.05 0.05 0.004" pos="-0.02 0 0.034"/>
      <geom class="collision" size="0.05 0.05 0.004" pos="-0.02 0 0.034" euler="0 0 0.7854"/>
      <site name="stove_cook_region" class="region" pos="-0.02 0 0.033" size="0.04 0.04 0.005"/>
      <body name="stove_knob" pos="0.085 -0.085 0.03">
        <joint name="stove_knob" type="hinge" axis="0 0 1" limited="true" range="0 1.6" damping="0.02"
               frictionloss="0.01" armature="0.001"/>
        <geom class="visual" type="cylinder" size="0.018 0.006" pos="0 0 0.006" material="metal"/>
        <geom name="stove_knob_bar" class="moving_fixture" size="0.022 0.007 0.012" pos="0 0 0.024"
              rgba="0.92 0.92 0.92 1"/>
      </body>
    </body>

    <!-- wine rack: a stand with four posts; the bottle stands between them -->
    <body name="wine_rack" pos="0.18 0.40 0.8">
      <geom class="fixture" size="0.07 0.07 0.02" pos="0 0 0.02" material="wood"/>
      <geom class="fixture" size="0.006 0.006 0.05" pos="0.052 0.052 0.09" material="wood"/>
      <geom class="fixture" size="0.006 0.006 0.05" pos="-0.052 0.052 0.09" material="wood"/>
      <geom class="fixture" size="0.006 0.006 0.05" pos="0.052 -0.052 0.09" material="wood"/>
      <geom class="fixture" size="0.006 0.006 0.05" pos="-0.052 -0.052 0.09" material="wood"/>
      <site name="wine_rack_top_region" class="region" pos="0 0 0.035" size="0.025 0.025 0.005"/>
    </body>

    <!-- objects (initial poses are set by the initial state, these are only the defaults) -->
    <body name="bowl" pos="0.08 0.02 0.8">
      <freejoint name="bowl"/>
      <geom class="object" size="0.034 0.034 0.003" pos="0 0 0.003" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="0.0390 0.0000 0.027" euler="0 0 0.0000" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="0.0276 0.0276 0.027" euler="0 0 0.7854" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="0.0000 0.0390 0.027" euler="0 0 1.5708" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="-0.0276 0.0276 0.027" euler="0 0 2.3562" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="-0.0390 0.0000 0.027" euler="0 0 3.1416" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="-0.0276 -0.0276 0.027" euler="0 0 3.9270" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="0.0000 -0.0390 0.027" euler="0 0 4.7124" material="bowl"/>
      <geom class="object" size="0.003 0.0176 0.021" pos="0.0276 -0.0276 0.027" euler="0 0 5.4978" material="bowl"/>
      <site name="bowl_support" class="region" pos="0 0 0.006" size="0.03 0.03 0.001"/>
    </body>
    <body name="plate" pos="0.25 -0.17 0.8">
      <freejoint name="plate"/>
      <geom class="visual" type="cylinder" size="0.07 0.008" pos="0 0 0.008" material="plate"/>
      <geom class="collision" size="0.058 0.058 0.008" pos="0 0 0.008"/>
      <site name="plate_support" class="region" pos="0 0 0.016" size="0.04 0.04 0.001"/>
    </body>
    <body name="cream_cheese" pos="0.24 0.15 0.8">
      <freejoint name="cream_cheese"/>
      <geom class="object" size="0.026 0.018 0.016" pos="0 0 0.016" rgba="0.55 0.75 0.95 1"/>
    </body>
    <body name="wine_bottle" pos="-0.06 0.08 0.8">
      <freejoint name="wine_bottle"/>
      <geom class="visual" type="cylinder" size="0.033 0.06" pos="0 0 0.06" material="bottle"/>
      <geom class="visual" type="cylinder" size="0.013 0.025" pos="0 0 0.145" material="bottle"/>
      <geom class="collision" size="0.027 0.027 0.06" pos="0 0 0.06"/>
      <geom class="collision" size="0.0095 0.0095 0.025" pos="0 0 0.145"/>
    </body>

    <include file="gripper.xml"/>
  </worldbody>
  <include file="gripper_control.xml"/>
</mujoco>
