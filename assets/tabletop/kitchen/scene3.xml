<!-- tabletop-kitchen scene 3 (after LIBERO-90's KITCHEN_SCENE3): a stove, a frying pan and a moka pot. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene3">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="frying_pan_init_region" class="region" pos="0.14 -0.04 0.795" size="0.025 0.025 0.005"/>
    <site name="moka_pot_init_region" class="region" pos="0.04 0.24 0.795" size="0.025 0.025 0.005"/>
    <body name="stove" pos="-0.2 -0.18 0.8">
      <include file="stove.xml"/>
    </body>
    <include file="objects/frying_pan.xml"/>
    <include file="objects/moka_pot.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
