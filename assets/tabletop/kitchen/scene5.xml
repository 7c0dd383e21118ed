<!-- tabletop-kitchen scene 5 (after LIBERO-90's KITCHEN_SCENE5): a cabinet (its top drawer open), a black bowl, a plate and a ketchup bottle. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene5">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="black_bowl_init_region" class="region" pos="0.1 -0.04 0.795" size="0.025 0.025 0.005"/>
    <site name="plate_init_region" class="region" pos="0.22 -0.25 0.795" size="0.02 0.02 0.005"/>
    <site name="ketchup_init_region" class="region" pos="0.0 -0.26 0.795" size="0.02 0.02 0.005"/>
    <body name="cabinet" pos="-0.3 0.25 0.8">
      <include file="cabinet.xml"/>
    </body>
    <include file="objects/black_bowl.xml"/>
    <include file="objects/plate.xml"/>
    <include file="objects/ketchup.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
