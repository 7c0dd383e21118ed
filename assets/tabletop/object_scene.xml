<!-- tabletop-object: pick a grocery item and place it in the basket (after LIBERO-Object). The scene
     holds the basket and all ten items; each task puts its target and five distractors on the table
     and takes the other four out of the world (no contacts, not drawn, held still). Table top at
     z = 0.8; object bodies have their origin at the bottom centre. -->
<mujoco model="tabletop-object">
  <include file="common.xml"/>
  <asset>
    <material name="basket" rgba="0.72 0.55 0.32 1" specular="0.1"/>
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
    <!-- placement regions (as LIBERO-Object: one target region, five others): world sites 5 mm
         below the table top with half-height 5 mm (their top face is the table top) -->
    <site name="target_object_region" class="region" pos="0.08 -0.03 0.795" size="0.03 0.03 0.005"/>
    <site name="other_object_region_0" class="region" pos="0.22 -0.25 0.795" size="0.025 0.025 0.005"/>
    <site name="other_object_region_1" class="region" pos="-0.02 -0.27 0.795" size="0.025 0.025 0.005"/>
    <site name="other_object_region_2" class="region" pos="0.25 0.03 0.795" size="0.025 0.025 0.005"/>
    <site name="other_object_region_3" class="region" pos="0.17 0.27 0.795" size="0.025 0.025 0.005"/>
    <site name="other_object_region_4" class="region" pos="-0.18 -0.10 0.795" size="0.025 0.025 0.005"/>

    <!-- basket: 0.2 x 0.2, walls 9 cm tall -->
    <body name="basket" pos="-0.22 0.20 0.8">
      <geom class="fixture" size="0.1 0.1 0.005" pos="0 0 0.005" material="basket"/>
      <geom class="fixture" size="0.1 0.005 0.04" pos="0 0.095 0.05" material="basket"/>
      <geom class="fixture" size="0.1 0.005 0.04" pos="0 -0.095 0.05" material="basket"/>
      <geom class="fixture" size="0.005 0.09 0.04" pos="0.095 0 0.05" material="basket"/>
      <geom class="fixture" size="0.005 0.09 0.04" pos="-0.095 0 0.05" material="basket"/>
      <site name="basket_contain_region" class="region" pos="0 0 0.05" size="0.085 0.085 0.04"/>
    </body>

    <!-- the grocery items, parked away from the table until an initial state places them. A
         cylinder is drawn as a cylinder and collides as a box (half side 0.8 r): box contacts keep
         it standing, and the gripper closes on flat faces. -->
    <body name="alphabet_soup" pos="2.0 2.0 0.5">
      <freejoint name="alphabet_soup"/>
      <geom class="visual" type="cylinder" size="0.033 0.0425" pos="0 0 0.0425" rgba="0.85 0.12 0.1 1"/>
      <geom class="collision" size="0.0264 0.0264 0.0425" pos="0 0 0.0425"/>
    </body>
    <body name="cream_cheese" pos="2.3 2.0 0.5">
      <freejoint name="cream_cheese"/>
      <geom class="object" size="0.032 0.022 0.018" pos="0 0 0.018" rgba="0.55 0.75 0.95 1"/>
    </body>
    <body name="salad_dressing" pos="2.6 2.0 0.5">
      <freejoint name="salad_dressing"/>
      <geom class="visual" type="cylinder" size="0.027 0.07" pos="0 0 0.07" rgba="0.25 0.65 0.2 1"/>
      <geom class="collision" size="0.0216 0.0216 0.07" pos="0 0 0.07"/>
    </body>
    <body name="bbq_sauce" pos="2.9 2.0 0.5">
      <freejoint name="bbq_sauce"/>
      <geom class="visual" type="cylinder" size="0.03 0.06" pos="0 0 0.06" rgba="0.45 0.22 0.08 1"/>
      <geom class="collision" size="0.024 0.024 0.06" pos="0 0 0.06"/>
    </body>
    <body name="ketchup" pos="3.2 2.0 0.5">
      <freejoint name="ketchup"/>
      <geom class="object" size="0.025 0.017 0.0625" pos="0 0 0.0625" rgba="0.8 0.1 0.5 1"/>
    </body>
    <body name="tomato_sauce" pos="3.5 2.0 0.5">
      <freejoint name="tomato_sauce"/>
      <geom class="visual" type="cylinder" size="0.035 0.035" pos="0 0 0.035" rgba="0.95 0.5 0.1 1"/>
      <geom class="collision" size="0.0279 0.0279 0.035" pos="0 0 0.035"/>
    </body>
    <body name="butter" pos="3.8 2.0 0.5">
      <freejoint name="butter"/>
      <geom class="object" size="0.035 0.02 0.015" pos="0 0 0.015" rgba="0.95 0.88 0.3 1"/>
    </body>
    <body name="milk" pos="4.1 2.0 0.5">
      <freejoint name="milk"/>
      <geom class="object" size="0.0275 0.0275 0.07" pos="0 0 0.07" rgba="0.93 0.93 0.93 1"/>
    </body>
    <body name="chocolate_pudding" pos="4.4 2.0 0.5">
      <freejoint name="chocolate_pudding"/>
      <geom class="object" size="0.03 0.0225 0.025" pos="0 0 0.025" rgba="0.45 0.25 0.6 1"/>
    </body>
    <body name="orange_juice" pos="4.7 2.0 0.5">
      <freejoint name="orange_juice"/>
      <geom class="object" size="0.029 0.029 0.065" pos="0 0 0.065" rgba="0.15 0.22 0.62 1"/>
    </body>

    <include file="gripper.xml"/>
  </worldbody>
  <include file="gripper_control.xml"/>
</mujoco>
