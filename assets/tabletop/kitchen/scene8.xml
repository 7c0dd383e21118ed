<!-- tabletop-kitchen scene 8 (after LIBERO-90's KITCHEN_SCENE8): a stove (turned on) and two moka pots, the right one and the left one. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene8">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="moka_pot_init_region" class="region" pos="0.1 0.22 0.795" size="0.02 0.02 0.005"/>
    <site name="moka_pot_2_init_region" class="region" pos="0.1 0.04 0.795" size="0.02 0.02 0.005"/>
    <body name="stove" pos="-0.2 -0.15 0.8">
      <include file="stove.xml"/>
    </body>
    <include file="objects/moka_pot.xml"/>
    <include file="objects/moka_pot_2.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
