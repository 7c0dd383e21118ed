<!-- tabletop-kitchen scene 4 (after LIBERO-90's KITCHEN_SCENE4): a cabinet (its bottom drawer open), a wine rack, a black bowl and a wine bottle. Table top at
     z = 0.8; +x faces the agentview camera; fixtures open toward +x. Object bodies have their origin
     at the bottom centre. Sites of class "region" are predicate and placement regions (box
     half-sizes; not drawn): world sites 5 mm below the table top with half-height 5 mm. -->
<mujoco model="tabletop-kitchen-scene4">
  <include file="../common.xml"/>
  <include file="kitchen_common.xml"/>
  <worldbody>
    <include file="../arena.xml"/>
    <include file="table.xml"/>
    <site name="black_bowl_init_region" class="region" pos="0.12 -0.12 0.795" size="0.025 0.025 0.005"/>
    <site name="wine_bottle_init_region" class="region" pos="0.18 0.12 0.795" size="0.02 0.02 0.005"/>
    <body name="cabinet" pos="-0.3 0.24 0.8">
      <include file="cabinet.xml"/>
    </body>
    <body name="wine_rack" pos="0.14 0.4 0.8">
      <include file="wine_rack.xml"/>
    </body>
    <include file="objects/black_bowl.xml"/>
    <include file="objects/wine_bottle.xml"/>
    <include file="../gripper.xml"/>
  </worldbody>
  <include file="../gripper_control.xml"/>
</mujoco>
